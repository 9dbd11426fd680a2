#!/usr/bin/env python3
"""Regenerates the bad-input corpus of tests/data/bad/; bad_input_test.cpp
asserts the exact error of each file. Run from this folder: python3 make_bad.py"""
import io
import struct
import zipfile

TET_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def write(name, data):
    with open(name, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def binary_stl(count, triangles, header=b"binary"):
    b = header.ljust(80, b"\0") + struct.pack("<I", count)
    for f in triangles:
        b += struct.pack("<3f", 0, 0, 0)
        for i in f:
            b += struct.pack("<3f", *TET_V[i])
        b += b"\0\0"
    return b


def ascii_stl(coords):
    s = "solid bad\n"
    for tri in coords:
        s += " facet normal 0 0 0\n  outer loop\n"
        for v in tri:
            s += "   vertex %s %s %s\n" % v
        s += "  endloop\n endfacet\n"
    return s + "endsolid bad\n"


def threemf(model, extra=(), rels_target="/3D/3dmodel.model", model_name="3D/3dmodel.model",
            level=6):
    bio = io.BytesIO()
    z = zipfile.ZipFile(bio, "w", zipfile.ZIP_DEFLATED, compresslevel=level)
    z.writestr("[Content_Types].xml",
               '<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.openxmlformats'
               '.org/package/2006/content-types"><Default Extension="model" ContentType="appli'
               'cation/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
    z.writestr("_rels/.rels",
               '<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.'
               'openxmlformats.org/package/2006/relationships"><Relationship Target="%s" '
               'Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
               '</Relationships>' % rels_target)
    if model is not None:
        z.writestr(model_name, model)
    for name, data in extra:
        z.writestr(name, data)
    z.close()
    return bio.getvalue()


def model_xml(resources, build):
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xmlns="http://'
            'schemas.microsoft.com/3dmanufacturing/core/2015/02">\n<resources>\n%s\n</resources>'
            '\n<build>%s</build>\n</model>\n' % (resources, build))


TET_OBJECT = ('<object id="1" type="model"><mesh><vertices>%s</vertices><triangles>%s'
              '</triangles></mesh></object>' % (
                  "".join('<vertex x="%g" y="%g" z="%g"/>' % v for v in TET_V),
                  "".join('<triangle v1="%d" v2="%d" v3="%d"/>' % f for f in TET_F)))

# Meshes.
write("empty.stl", b"")
write("empty.obj", b"")
write("truncated_binary.stl", binary_stl(4, TET_F)[:84 + 50 * 2 + 20])
write("lying_count_binary.stl", binary_stl(3_000_000_000, TET_F))
write("nan_coordinate.stl", ascii_stl([[("0", "0", "0"), ("1", "0", "0"), ("nan", "1", "0")]]))
write("truncated_ascii.stl", ascii_stl([[("0", "0", "0"), ("1", "0", "0"), ("0", "1", "0")]])[:70])
write("binary_as_ascii.stl", b"solid " + bytes(range(256)) * 2)
write("inf_coordinate.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n")
write("index_out_of_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
# Over-long lines (OBJ over 64 KiB, G-code over 1 MiB) are made by bad_input_test.cpp.
write("enormous_counts.off", "OFF\n2000000000 2000000000 0\n0 0 0\n")
write("lying_counts.off", "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n")
write("enormous_count.ply", "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n0 0 0\n")
ply_head = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty "
            "float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n")
write("truncated_binary.ply", ply_head.encode() + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
      + b"\x03\x00")
write("nan_coordinate.ply", ply_head.encode() + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0,
      float("nan"), 0) + struct.pack("<B3i", 3, 0, 1, 2))
write("no_triangles.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")

# 3MF.
write("not_a_zip.3mf", b"PK\x03\x04 this is not really a zip archive" + b"\0" * 40)
write("empty.3mf", b"")
# 17 MiB of spaces deflate to about 17 KiB: over the 250:1 ratio allowed above 16 MiB.
bomb = model_xml(TET_OBJECT, '<item objectid="1"/>')
bomb = bomb.replace("<resources>", "<resources>" + " " * (17 << 20))
write("zip_bomb.3mf", threemf(bomb, level=9))
write("path_climbs_out.3mf", threemf(None, extra=[("../../evil.model", model_xml(
    TET_OBJECT, '<item objectid="1"/>'))], rels_target="/../../evil.model"))
write("path_absolute.3mf", threemf(None, extra=[("/etc/evil.model", model_xml(
    TET_OBJECT, '<item objectid="1"/>'))], rels_target="/etc/evil.model"))
write("component_cycle.3mf", threemf(model_xml(
    '<object id="2" type="model"><components><component objectid="3"/></components></object>'
    '<object id="3" type="model"><components><component objectid="2"/></components></object>',
    '<item objectid="2"/>')))
# A chain of 40 components, deeper than the 32 allowed.
write("components_too_deep.3mf", threemf(model_xml(TET_OBJECT + "".join(
    '<object id="%d" type="model"><components><component objectid="%d"/></components></object>'
    % (i, i - 1) for i in range(2, 42)), '<item objectid="41"/>')))
write("nan_vertex.3mf", threemf(model_xml(TET_OBJECT.replace('x="1"', 'x="NaN"'),
                                          '<item objectid="1"/>')))
write("bad_xml.3mf", threemf('<?xml version="1.0"?>\n<model unit="millimeter">\n<resources>\n'
                             '<object id="1"><mesh><vertices><vertex x="0"\n'))

# G-code.
write("absurd_numbers.gcode", "; filament_diameter = 1.75\nM83\nG1 X10 Y10\nG1 X" + "9" * 400 + " E1\n")
write("absurd_coordinate.gcode", "; filament_diameter = 1.75\nM83\nG1 X0 Y0\nG1 X2000000 Y0 E1\n")
write("garbage.gcode", b"; filament_diameter = 1.75\nM83\nG1 X1 E1\n\x00\x01\xff\xfe binary\n")
write("no_moves.gcode", "; only a comment\nM104 S200\n")

# Profiles.
write("truncated_material.json", '{"kind": "material", "name": "PLA", "density_g_cm3": 1.2')
write("negative_density.json", '{"kind": "material", "name": "PLA", "density_g_cm3": -1.24}')

# One small mesh per defect class of the test meshes (tests/data/mesh/README.md), on a 10 mm cube
# (outward triangles) and tetrahedra. bad_input_test.cpp runs `rolypoly design` on each.
CUBE_V = [(x, y, z) for z in (0, 10) for y in (0, 10) for x in (0, 10)]
CUBE_F = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
          (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]


def obj(vertices, faces, comment):
    s = "# %s\n" % comment
    s += "".join("v %g %g %g\n" % v for v in vertices)
    return s + "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in faces)


def moved(vertices, dx, dy=0, dz=0):
    return [(x + dx, y + dy, z + dz) for x, y, z in vertices]


def two(vertices_a, faces_a, vertices_b, faces_b):
    n = len(vertices_a)
    return vertices_a + vertices_b, faces_a + [tuple(i + n for i in f) for f in faces_b]


TET10_V = [(0, 0, 0), (10, 0, 0), (0, 10, 0), (0, 0, 10)]
write("open.obj", obj(CUBE_V, CUBE_F[2:], "a cube without its bottom face: a hole"))
# Two tetrahedra sharing the edge (0,0,0)-(0,0,10): four triangles on one edge.
v, f = two(TET10_V, TET_F, [(0, 0, 0), (-10, 0, 0), (0, -10, 0), (0, 0, 10)], TET_F)
write("non_manifold_edge.obj", obj(v, f, "two tetrahedra sharing one edge"))
# Two tetrahedra touching at the vertex (0,0,0) only: a bow-tie.
v, f = two(TET10_V, TET_F, [(-x, -y, -z) for x, y, z in TET10_V], TET_F)
write("non_manifold_vertex.obj", obj(v, f, "two tetrahedra sharing one vertex"))
write("inverted.obj", obj(CUBE_V, [(a, c, b) for a, b, c in CUBE_F], "a cube turned inside out"))
write("inconsistent.obj", obj(CUBE_V, [(a, c, b) for a, b, c in CUBE_F[:2]] + CUBE_F[2:],
                              "a cube with its bottom face flipped"))
v, f = two(CUBE_V, CUBE_F, moved(CUBE_V, 5, 5, 5), CUBE_F)
write("self_intersecting.obj", obj(v, f, "two cubes pushed into each other"))
v = list(CUBE_V)
v[7] = (5, 5, -5)
write("self_intersecting_shell.obj",
      obj(v, CUBE_F, "a cube with its top corner pushed through its bottom: one shell through itself"))
write("degenerate.obj", obj(CUBE_V + [(5, 0, 0)], CUBE_F + [(0, 8, 1), (2, 2, 6)],
                            "a cube with a zero-area sliver on an edge and a repeated index"))
v, f = two(CUBE_V, CUBE_F, moved(CUBE_V, 30), CUBE_F)
write("several_shells.obj", obj(v, f, "two cubes side by side"))
