# Cura 4.13 post-processing script: runs `rolypoly postprocess` on the G-code Cura is about
# to save, so that every export is checked (and, within safe bounds, corrected) to print a
# toy that rights itself. Install: see README.md beside this file.
#
# Cura hands a script a list of strings (header, start code, one element per ";LAYER:n",
# end code) and ignores exceptions a script raises. So this script never raises: on any
# failure it returns the G-code unchanged apart from a "; rolypoly: ERROR" block in the
# header, and shows a message.

import json
import os
import shutil
import subprocess
import tempfile
from typing import List, Optional, Tuple

from UM.Application import Application
from UM.Logger import Logger
from UM.Message import Message

from ..Script import Script

BLOCK_BEGIN = "; rolypoly postprocess begin"
BLOCK_END = "; rolypoly postprocess end"
REPORT_PREFIX = "; rolypoly: "

# rolypoly's documented exit codes (README.md of rolypoly, "Exit codes").
EXIT_MEANINGS = {
    1: "internal failure",
    2: "bad command line",
    3: "input error",
    5: "would not right itself",
    9: "cannot write the G-code",
}

# Measuring a large print takes seconds; more than this means something hangs.
TIMEOUT_S = 600


class RolyPoly(Script):
    def getSettingDataString(self) -> str:
        return """{
            "name": "RolyPoly self-righting check",
            "key": "RolyPoly",
            "metadata": {},
            "version": 2,
            "settings": {
                "design_path": {
                    "label": "design.json",
                    "description": "Full path to the design.json that rolypoly design wrote for this toy. Empty: the ROLYPOLY_DESIGN environment variable, or the design.json beside the loaded model file.",
                    "type": "str",
                    "default_value": ""
                },
                "rolypoly_path": {
                    "label": "rolypoly executable",
                    "description": "The rolypoly program: a name looked up on PATH or a full path such as /usr/local/bin/rolypoly.",
                    "type": "str",
                    "default_value": "rolypoly"
                },
                "max_lean_deg": {
                    "label": "Largest rest lean",
                    "description": "A toy that rights itself but rests leaning more than this fails the export with a warning (rolypoly postprocess --max-lean).",
                    "type": "float",
                    "unit": "°",
                    "default_value": 1.5,
                    "minimum_value": "0.1"
                },
                "check_only": {
                    "label": "Check only",
                    "description": "Report in the G-code header without correcting the infill extrusion.",
                    "type": "bool",
                    "default_value": false
                }
            }
        }"""

    def execute(self, data: List[str]) -> List[str]:
        try:
            return self._execute(data)
        except Exception as e:  # Cura would skip the script silently: make it visible.
            Logger.logException("e", "RolyPoly post-processing failed")
            return self._fail(data, ["internal error in the RolyPoly script: %s" % e])

    def _execute(self, data: List[str]) -> List[str]:
        if not data:
            return data
        executable = self._find_executable()
        if executable is None:
            return self._fail(data, [
                "cannot find the rolypoly program '%s'" % self._setting("rolypoly_path", "rolypoly"),
                "set 'rolypoly executable' in Extensions > Post Processing > Modify G-Code "
                "to its full path (e.g. /usr/local/bin/rolypoly)"])
        design = self._design_path()
        check_only = bool(self.getSettingValueByKey("check_only"))
        original = [remove_blocks(element) for element in data]

        work_dir = tempfile.mkdtemp(prefix="rolypoly-cura-")
        try:
            gcode_path = os.path.join(work_dir, "print.gcode")
            with open(gcode_path, "wb") as f:
                f.write("".join(original).encode("utf-8"))
            command = [executable, "postprocess", "--json", "-q"]
            if design:
                command += ["--design", design]
            diameter = filament_diameter_mm()
            if diameter is not None:
                command += ["--filament-diameter", "%g" % diameter]
            max_lean = self.getSettingValueByKey("max_lean_deg")
            if max_lean is not None and float(max_lean) > 0:
                command += ["--max-lean", "%g" % float(max_lean)]
            if check_only:
                command += ["--check-only"]
            command.append(gcode_path)
            Logger.log("i", "RolyPoly: running %s", " ".join(command))
            try:
                run = subprocess.run(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, timeout=TIMEOUT_S)
            except (OSError, subprocess.TimeoutExpired) as e:
                return self._fail(data, ["cannot run %s: %s" % (executable, e)])
            # The temporary file means nothing to the user: name it as Cura's G-code.
            stdout = run.stdout.decode("utf-8", "replace").replace(gcode_path, "the G-code")
            stderr = run.stderr.decode("utf-8", "replace").replace(gcode_path, "the G-code")
            stderr = stderr.replace(work_dir, "<temporary folder>")
            if run.returncode != 0:
                meaning = EXIT_MEANINGS.get(run.returncode, "failure")
                lines = ["rolypoly postprocess failed (exit %d: %s); the G-code is unchanged"
                         % (run.returncode, meaning)]
                lines += [l for l in stderr.splitlines() if l.strip()] or ["(no message)"]
                if run.returncode == 3 and not design:
                    lines.append("set 'design.json' in this script's settings (Extensions > "
                                 "Post Processing > Modify G-Code) to the toy's design.json")
                return self._fail(data, lines)
            with open(gcode_path, "rb") as f:
                processed = f.read().decode("utf-8", "replace")
        finally:
            shutil.rmtree(work_dir, ignore_errors=True)

        _, _, block = split_block(processed.splitlines(keepends=True))
        if block:
            try:
                result = resplit(original, processed)
            except ValueError as e:
                return self._fail(data, ["cannot put rolypoly's output back into Cura's layers: %s" % e])
        else:
            # --check-only leaves the file alone: its report is what rolypoly printed.
            block = [BLOCK_BEGIN + " (check only, G-code not edited)\n"] + [
                REPORT_PREFIX + l + "\n" for l in report_lines(stdout)] + [BLOCK_END + "\n"]
            result = insert_in_header(original, block)
        summary = [l[len(REPORT_PREFIX):].strip() for l in block if l.startswith(REPORT_PREFIX)]
        Logger.log("i", "RolyPoly: %s", "; ".join(summary))
        show_message("\n".join(summary), Message.MessageType.POSITIVE)
        return result

    def _setting(self, key: str, default: str) -> str:
        value = self.getSettingValueByKey(key)
        # A path pasted from a file manager may come quoted.
        text = str(value).strip().strip("\"'").strip() if value is not None else ""
        return text or default

    def _find_executable(self) -> Optional[str]:
        name = os.path.expanduser(self._setting("rolypoly_path", "rolypoly"))
        if os.sep in name:
            return name if os.path.isfile(name) and os.access(name, os.X_OK) else None
        return shutil.which(name)

    def _design_path(self) -> str:
        """The design.json to check against; "" lets rolypoly look (ROLYPOLY_DESIGN)."""
        given = self._setting("design_path", "")
        if given:
            return os.path.abspath(os.path.expanduser(given))
        if os.environ.get("ROLYPOLY_DESIGN"):
            return ""
        return design_beside_loaded_model() or ""

    def _fail(self, data: List[str], lines: List[str]) -> List[str]:
        Logger.log("e", "RolyPoly: %s", " | ".join(lines))
        show_message("\n".join(lines), Message.MessageType.ERROR)
        block = [BLOCK_BEGIN + "\n"] + [REPORT_PREFIX + "ERROR " + one_line(l) + "\n"
                                        for l in lines] + [BLOCK_END + "\n"]
        return insert_in_header([remove_blocks(element) for element in data], block)


def report_lines(stdout: str) -> List[str]:
    """"key = value" lines from `rolypoly postprocess --json`'s "report" object."""
    try:
        report = json.loads(stdout).get("report", {})
        # body_hash vouches for a file rolypoly wrote itself: this one it did not.
        lines = ["%s = %s" % (one_line(str(k)), one_line(str(v)))
                 for k, v in report.items() if k != "body_hash"]
    except (ValueError, AttributeError):
        lines = [one_line(l) for l in stdout.splitlines() if l.strip()]
    return lines or ["(no report)"]


def one_line(text: str) -> str:
    return " ".join(text.replace("\r", " ").split())


def show_message(text: str, message_type: "Message.MessageType") -> None:
    # Headless (no Cura window), there is nobody to show it to: the log has it.
    if Application.getInstance() is None:
        return
    Message(text, title="RolyPoly", lifetime=0 if message_type == Message.MessageType.ERROR else 30,
            message_type=message_type).show()


def filament_diameter_mm() -> Optional[float]:
    """Cura's material_diameter: first extruder's, else the global stack's; None if unknown."""
    application = Application.getInstance()
    stack = application.getGlobalContainerStack() if application is not None else None
    if stack is None:
        return None
    stacks = list(getattr(stack, "extruderList", None) or [])[:1] + [stack]
    for s in stacks:
        try:
            value = float(s.getProperty("material_diameter", "value"))
        except (TypeError, ValueError):
            continue
        if value > 0:
            return value
    return None


def design_beside_loaded_model() -> Optional[str]:
    """The design.json beside the model file(s) on the build plate, when there is exactly one."""
    try:
        from UM.Scene.Iterator.DepthFirstIterator import DepthFirstIterator
        scene = Application.getInstance().getController().getScene()
        found = set()
        for node in DepthFirstIterator(scene.getRoot()):
            mesh = node.getMeshData()
            name = mesh.getFileName() if mesh is not None else None
            if name:
                candidate = os.path.join(os.path.dirname(name), "design.json")
                if os.path.isfile(candidate):
                    found.add(os.path.abspath(candidate))
        return found.pop() if len(found) == 1 else None
    except Exception:  # No scene (headless) or an unexpected node type: rolypoly will say.
        return None


def split_block(lines: List[str]) -> Tuple[List[str], Optional[int], List[str]]:
    """Lines without rolypoly's report block(s), the index the first stood at, its lines."""
    rest, block, at, inside = [], [], None, False
    for line in lines:
        if not inside and line.startswith(BLOCK_BEGIN):
            inside = True
            if at is None:
                at = len(rest)
            else:
                block = []  # only the last block counts; the slicer's file has at most one
        if inside:
            block.append(line)
            if line.startswith(BLOCK_END):
                inside = False
            continue
        rest.append(line)
    if inside:
        raise ValueError("the report block has no '%s' line" % BLOCK_END)
    return rest, at, block


def remove_blocks(element: str) -> str:
    try:
        return "".join(split_block(element.splitlines(keepends=True))[0])
    except ValueError:  # a cut-off block is not ours to repair
        return element


def insert_in_header(data: List[str], block: List[str]) -> List[str]:
    """A copy of data with block after the leading comment lines of the header element."""
    lines = data[0].splitlines(keepends=True)
    at = 0
    while at < len(lines) and (lines[at].startswith(";") or not lines[at].strip()):
        at += 1
    if at > 0 and not lines[at - 1].endswith("\n"):
        lines[at - 1] += "\n"
    return ["".join(lines[:at] + block + lines[at:])] + list(data[1:])


def resplit(original: List[str], processed: str) -> List[str]:
    """Cuts rolypoly's output back into the elements of `original`.

    rolypoly only inserts its block and rewrites numbers inside existing lines, so line i
    of the output without the block is line i of the input: every element boundary keeps
    its line (and its column where the line is unchanged). The block goes to the element
    holding the line before it, the header.
    """
    old_lines = "".join(original).splitlines(keepends=True)
    new_lines, block_at, block = split_block(processed.splitlines(keepends=True))
    if len(new_lines) != len(old_lines):
        raise ValueError("rolypoly changed the number of lines (%d, was %d)"
                         % (len(new_lines), len(old_lines)))
    old_starts, new_starts = [0], [0]
    for old, new in zip(old_lines, new_lines):
        old_starts.append(old_starts[-1] + len(old))
        new_starts.append(new_starts[-1] + len(new))
    # Element boundaries as offsets into the output without the block.
    cuts, offset, line = [0], 0, 0
    for element in original[:-1]:
        offset += len(element)
        while line + 1 < len(old_starts) and old_starts[line + 1] <= offset:
            line += 1
        column = offset - old_starts[line]
        if column == 0 or line >= len(new_lines):
            cut = new_starts[line]
        elif new_lines[line] == old_lines[line]:
            cut = new_starts[line] + column
        else:  # a rewritten line that Cura had cut: keep it whole in the earlier element
            cut = new_starts[line + 1]
        cuts.append(max(cut, cuts[-1]))
    text = "".join(new_lines)
    cuts.append(len(text))
    elements = [text[cuts[i]:cuts[i + 1]] for i in range(len(original))]
    if block:
        position = new_starts[block_at]
        index = 0
        if position > 0:
            index = next(i for i in range(len(elements)) if cuts[i] < position <= cuts[i + 1])
        local = position - cuts[index]
        elements[index] = elements[index][:local] + "".join(block) + elements[index][local:]
    return elements
