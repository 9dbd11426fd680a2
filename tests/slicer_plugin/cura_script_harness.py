#!/usr/bin/env python3
"""Runs slicer_plugin/cura/RolyPoly.py inside Cura 4.13's own post-processing machinery.

Real, from Debian's `cura` and `python3-uranium` packages: the Script base class
(/usr/lib/cura/plugins/PostProcessingPlugin/Script.py), PostProcessingPlugin.loadScripts
(which imports the script as Cura does, from a scripts/ folder), PostProcessingPlugin.execute
(the loop that calls execute(data), swallows exceptions and appends ";POSTPROCESSED"),
Uranium's ContainerRegistry, DefinitionContainer, ContainerStack, InstanceContainer (the
script's settings), Message and Logger.

Stubbed, because Cura's application is a Qt GUI that cannot start headless:
- the application: a subclass of Uranium's non-Qt UM.Application.Application that runs
  callLater() and queued signals at once, records shown messages instead of drawing
  them, and gives execute() the scene (its gcode_dict, and a real UM SceneNode as
  root) and the active build plate (0);
- the global container stack: a real ContainerStack over a one-setting definition
  (material_diameter = 1.75 mm) instead of a whole printer.

G-code comes from CuraEngine and is split as Cura's backend receives it: header, start
code, one element per ";LAYER:n", end code.

Exit status: 0 all checks passed, 1 a check failed, 77 Cura/Uranium cannot be imported.
Usage: cura_script_harness.py CASE --script RolyPoly.py --rolypoly EXE --gcode G --work DIR
       [--design design.json]
CASE: rights_itself, check_only, design_beside_model (no design set; the loaded model
file lies in the design folder), would_not_right_itself, no_design, no_executable.
"""

import argparse
import os
import re
import sys
import types
import warnings

CURA_PLUGINS = "/usr/lib/cura/plugins"
DIST_PACKAGES = "/usr/lib/python3/dist-packages"

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
        print("FAIL: " + what)
    return condition


def import_cura():
    """Cura's PostProcessingPlugin package, or None when Cura/Uranium are not installed."""
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    warnings.simplefilter("ignore", DeprecationWarning)  # Uranium 4.13 imports `imp`
    for path in (CURA_PLUGINS, DIST_PACKAGES):
        if os.path.isdir(path) and path not in sys.path:
            sys.path.append(path)
    try:
        import PostProcessingPlugin.PostProcessingPlugin as plugin_module  # noqa: F401
        import PostProcessingPlugin.Script  # noqa: F401
    except Exception as e:  # ImportError, or PyQt5 built for another Python
        print("SKIP: cannot import Cura's PostProcessingPlugin: %s" % e)
        return None
    return plugin_module


class Headless:
    """The application stub and what it recorded."""

    def __init__(self):
        from UM.Application import Application
        from UM.Logger import Logger, LogOutput
        from UM.Signal import Signal
        from UM.Settings.ContainerRegistry import ContainerRegistry
        from UM.Settings.ContainerStack import ContainerStack
        from UM.Settings.DefinitionContainer import DefinitionContainer
        import UM.Settings.ContainerStack
        import UM.Settings.InstanceContainer
        from UM.VersionUpgradeManager import VersionUpgradeManager

        harness = self
        self.messages = []  # (text, MessageType)
        self.log = []
        from UM.Scene.SceneNode import SceneNode
        self.root = SceneNode()  # the build plate: a real scene graph, empty unless a case adds
        self.scene = types.SimpleNamespace(gcode_dict={}, getRoot=lambda: harness.root)

        class App(Application):
            def functionEvent(self, event):
                event.call()

            def showMessage(self, message):
                harness.messages.append((message.getText(), message.getMessageType()))

            def hideMessage(self, message):
                pass

            def getController(self):
                return types.SimpleNamespace(getScene=lambda: harness.scene)

            def getMultiBuildPlateModel(self):
                return types.SimpleNamespace(activeBuildPlate=0)

        class Recorder(LogOutput):
            def log(self, log_type, message):
                harness.log.append("%s %s" % (log_type, message))

        self.app = App("cura", "4.13.1", "7.9.0")
        Signal._app = self.app  # as QtApplication does; without it emit() does nothing
        self.app.showMessageSignal.connect(self.app.showMessage)
        VersionUpgradeManager(self.app)
        registry = ContainerRegistry(self.app)
        UM.Settings.InstanceContainer.setContainerRegistry(registry)
        UM.Settings.ContainerStack.setContainerRegistry(registry)
        Logger.addLogger(Recorder())

        machine = DefinitionContainer("harness_machine")
        machine.deserialize("""{"version": 2, "name": "harness machine", "metadata": {},
            "settings": {"material_diameter": {"label": "Diameter", "description": "",
            "type": "float", "unit": "mm", "default_value": 1.75}}}""")
        registry.addContainer(machine)
        stack = ContainerStack("harness_global")
        stack.addContainer(machine)
        self.app.setGlobalContainerStack(stack)


def load_script_like_cura(plugin_module, scripts_dir):
    """Cura's own loader, on an object holding only the attributes loadScripts uses."""
    holder = types.SimpleNamespace(_loaded_scripts={}, _script_labels={},
                                   _isScriptAllowed=plugin_module.PostProcessingPlugin._isScriptAllowed)
    plugin_module.PostProcessingPlugin.loadScripts(holder, scripts_dir)
    return holder._loaded_scripts.get("RolyPoly"), holder._script_labels.get("RolyPoly")


def run_like_cura(plugin_module, headless, script, data):
    """PostProcessingPlugin.execute as on File > Save, on the scene's G-code list."""
    headless.scene.gcode_dict = {0: list(data)}
    plugin = types.SimpleNamespace(_script_list=[script])
    plugin_module.PostProcessingPlugin.execute(plugin, None)
    return headless.scene.gcode_dict[0]


def add_loaded_model(root, file_name):
    """A model on the build plate as Cura's readers leave it: a node whose mesh names its file."""
    import numpy
    from UM.Mesh.MeshData import MeshData
    from UM.Scene.SceneNode import SceneNode
    node = SceneNode(root)
    node.setMeshData(MeshData(vertices=numpy.zeros((3, 3), dtype=numpy.float32), file_name=file_name))


def cura_split(text):
    """CuraEngine G-code as Cura's backend hands it over: header (the leading comment
    lines), start code, one element per ';LAYER:n', and the end code (after the last
    layer's ';TIME_ELAPSED:')."""
    lines = text.splitlines(keepends=True)
    i = 0
    while i < len(lines) and (lines[i].startswith(";") or not lines[i].strip()):
        i += 1
    header, rest = lines[:i], lines[i:]
    layer_starts = [k for k, l in enumerate(rest) if l.startswith(";LAYER:")]
    assert layer_starts, "no ;LAYER: in the G-code"
    last_elapsed = max(k for k, l in enumerate(rest) if l.startswith(";TIME_ELAPSED:"))
    bounds = layer_starts + [last_elapsed + 1]
    elements = ["".join(header), "".join(rest[:bounds[0]])]
    elements += ["".join(rest[a:b]) for a, b in zip(bounds, bounds[1:])]
    elements.append("".join(rest[bounds[-1]:]))
    return elements


def block_of(element):
    lines = element.splitlines()
    begin = [k for k, l in enumerate(lines) if l.startswith("; rolypoly postprocess begin")]
    end = [k for k, l in enumerate(lines) if l.startswith("; rolypoly postprocess end")]
    if len(begin) != 1 or len(end) != 1 or end[0] < begin[0]:
        return None, lines
    return lines[begin[0]:end[0] + 1], lines[:begin[0]] + lines[end[0] + 1:]


def without_cura_mark(element):
    return element[:-len(";POSTPROCESSED\n")] if element.endswith(";POSTPROCESSED\n") else element


E_WORD = re.compile(r"\bE-?[0-9]*\.?[0-9]+")


def check_shape_and_text(data, result, numbers_may_change):
    """Same elements and boundaries; header = original + block; other lines identical
    or (numbers_may_change) differing in their E word only."""
    check(len(result) == len(data), "list has %d elements, Cura gave %d" % (len(result), len(data)))
    if len(result) != len(data):
        return None
    check(result[0].endswith(";POSTPROCESSED\n"), "Cura's ;POSTPROCESSED mark missing")
    block, header_rest = block_of(without_cura_mark(result[0]))
    if not check(block is not None, "no single rolypoly block in the header element"):
        return None
    check(header_rest == data[0].splitlines(), "header element changed beyond the block")
    for k, element in enumerate(result[1:], 1):
        check(block_of(element)[0] is None, "a rolypoly block in element %d" % k)
    e_changed = 0
    for k in range(1, len(data)):
        old, new = data[k].splitlines(), result[k].splitlines()
        if not check(len(old) == len(new), "element %d has %d lines, was %d" % (k, len(new), len(old))):
            continue
        check([E_WORD.sub("E", l) for l in old[:1]] == [E_WORD.sub("E", l) for l in new[:1]],
              "element %d starts with %r, was %r" % (k, new[:1], old[:1]))
        for a, b in zip(old, new):
            if a == b:
                continue
            if numbers_may_change and E_WORD.sub("E", a) == E_WORD.sub("E", b):
                e_changed += 1
                continue
            check(False, "element %d: line %r became %r" % (k, a, b))
            break
    print("lines with a changed E: %d" % e_changed)
    return block


def report_value(block, key):
    for line in block:
        m = re.match(r"; rolypoly: %s = (.*)" % re.escape(key), line)
        if m:
            return m.group(1).strip()
    return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("case")
    parser.add_argument("--script", required=True)
    parser.add_argument("--rolypoly", required=True)
    parser.add_argument("--gcode", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--design", default="")
    args = parser.parse_args()
    args.design = os.path.abspath(args.design) if args.design else ""

    plugin_module = import_cura()
    if plugin_module is None:
        return 77
    headless = Headless()

    # Installed as a user would: a scripts/ folder holding RolyPoly.py.
    sys.dont_write_bytecode = True
    scripts_dir = os.path.join(args.work, "scripts")
    os.makedirs(scripts_dir, exist_ok=True)
    with open(args.script, "rb") as src, open(os.path.join(scripts_dir, "RolyPoly.py"), "wb") as dst:
        dst.write(src.read())
    script_class, label = load_script_like_cura(plugin_module, scripts_dir)
    if not check(script_class is not None, "Cura's loader did not load RolyPoly: %s" % headless.log):
        return 1
    print("loaded %r" % label)
    script = script_class()
    script.initialize()  # the settings stack from getSettingDataString
    check(script.getSettingValueByKey("rolypoly_path") == "rolypoly", "default executable")
    check(script.getSettingValueByKey("check_only") is False, "default check_only")
    check(script.getSettingValueByKey("max_lean_deg") == 1.5, "default max_lean_deg")

    # The executable goes through a wrapper that records its arguments.
    argv_log = os.path.join(args.work, "argv.txt")
    wrapper = os.path.join(args.work, "rolypoly-wrapper")
    with open(wrapper, "w") as f:
        f.write('#!/bin/sh\nprintf "%%s\\n" "$@" > "%s"\nexec "%s" "$@"\n' % (argv_log, args.rolypoly))
    os.chmod(wrapper, 0o755)
    executable = wrapper if args.case != "no_executable" else os.path.join(args.work, "none", "rolypoly")
    os.environ.pop("ROLYPOLY_DESIGN", None)
    script._instance.setProperty("rolypoly_path", "value", executable)
    beside_model = args.case == "design_beside_model"
    script._instance.setProperty("design_path", "value", "" if beside_model else args.design)
    if beside_model:
        add_loaded_model(headless.root, os.path.join(os.path.dirname(args.design), "toy.cura.3mf"))
    script._instance.setProperty("check_only", "value", args.case == "check_only")
    # The toy of the C++ test, designed for PrusaSlicer and sliced by CuraEngine, rests leaning
    # about 2°: the maker here allows 5°.
    script._instance.setProperty("max_lean_deg", "value", 5.0)

    with open(args.gcode, encoding="utf-8") as f:
        data = cura_split(f.read())
    print("Cura's list: %d elements (header, start, %d layers, end)" % (len(data), len(data) - 3))
    result = run_like_cura(plugin_module, headless, script, data)
    for line in (result[0].splitlines() if result else []):
        if line.startswith("; rolypoly"):
            print("  " + line)
    errors = [m for m in headless.messages if m[1] == 3]  # Message.MessageType.ERROR

    if args.case in ("rights_itself", "check_only", "design_beside_model"):
        block = check_shape_and_text(data, result, numbers_may_change=args.case != "check_only")
        check(not errors, "error message shown: %s" % errors)
        if block is not None:
            verdict = report_value(block, "verdict")
            check(verdict is not None and "rights itself" in verdict and "not" not in verdict,
                  "verdict %r" % verdict)
            check(report_value(block, "mass") is not None, "no mass in the report")
        argv = open(argv_log).read().split("\n") if os.path.exists(argv_log) else []
        check("--filament-diameter" in argv and argv[argv.index("--filament-diameter") + 1] == "1.75",
              "material_diameter of the global stack not passed: %s" % argv)
        check("--design" in argv and argv[argv.index("--design") + 1] == args.design,
              "design not passed: %s" % argv)
        check(("--check-only" in argv) == (args.case == "check_only"), "--check-only: %s" % argv)
        check("--max-lean" in argv and argv[argv.index("--max-lean") + 1] == "5",
              "max_lean_deg not passed: %s" % argv)
    else:
        check(len(result) == len(data), "list has %d elements, Cura gave %d" % (len(result), len(data)))
        check(result[1:] == data[1:], "G-code below the header changed on failure")
        block, rest = block_of(without_cura_mark(result[0]))
        check(block is not None and rest == data[0].splitlines(), "header: original + one block")
        error_lines = [l for l in (block or []) if l.startswith("; rolypoly: ERROR ")]
        check(error_lines, "no '; rolypoly: ERROR' line in the header")
        check(len(errors) == 1, "one error message shown, got %s" % headless.messages)
        expect = {"would_not_right_itself": "exit 5", "no_design": "exit 3",
                  "no_executable": "cannot find the rolypoly program"}[args.case]
        check(any(expect in l for l in error_lines), "%r not in the error block" % expect)
        check(errors and expect in errors[0][0], "%r not in the message" % expect)
    if FAILURES:
        print("log:\n  " + "\n  ".join(headless.log))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
