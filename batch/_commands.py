# SPDX-License-Identifier: GPL-3.0-or-later
"""Commands that run one AnimTools operator on a scene and save it: slerp, path, tcb, noise, noise-transform, ik, dynamics.

Each command is a table of settings: a command-line option and the operator
property it sets.  A ``--spec`` file gives the same properties by their
operator names; options win over the spec, and the operator's own defaults
fill in the rest.  Enum choices on the command line are the lower-case words
of the operator's UPPER_CASE identifiers (CONTRIBUTING.md, "One vocabulary").
"""

import json

import bpy

from ..operators import _common
from . import _cli
from ._cli import BakeError, UsageError


#: Options that set operator properties are stored under this prefix in the parsed arguments.
PROPERTY_DEST = "property_"


class Setting:
    """One operator property and the option that sets it.

    ``kind`` is ``"value"`` (``type`` converts the text), ``"flag"`` (present:
    True), ``"unflag"`` (present: False), ``"choice"`` (an enum, as
    lower-case words), ``"vector"`` (three numbers), ``"name"`` (one object)
    or ``"names"`` (objects: names, comma-separated lists or ``*``).
    """

    def __init__(self, flags, key, kind="value", type=str, help=None, required=False, metavar=None):
        self.flags = (flags,) if isinstance(flags, str) else tuple(flags)
        self.key, self.kind, self.type, self.help = key, kind, type, help
        self.required, self.metavar = required, metavar


def operator_properties(operator):
    """The operator's RNA properties by identifier."""
    return {p.identifier: p for p in operator.get_rna_type().properties if p.identifier != "rna_type"}


def default_of(operator, key):
    prop = operator_properties(operator)[key]
    if getattr(prop, "is_array", False):
        return tuple(prop.default_array)
    return prop.default


def enum_identifiers(operator, key):
    return [item.identifier for item in operator_properties(operator)[key].enum_items]


def check_setting(operator, key, value):
    """The spec ``value`` as the operator property ``key`` takes it; refuses a wrong type, naming both."""
    prop = operator_properties(operator)[key]
    shown = json.dumps(value)[:60]
    if prop.type == 'ENUM':
        choices = enum_identifiers(operator, key)
        if isinstance(value, str) and value.upper() in choices:
            return value.upper()
        raise UsageError(f"{key} must be one of {', '.join(choices)}; got {shown}")
    if getattr(prop, "is_array", False) and prop.array_length:
        if (not isinstance(value, list) or len(value) != prop.array_length
                or not all(_is_number(v) for v in value)):
            raise UsageError(f"{key} must be a list of {prop.array_length} numbers; got {shown}")
        return tuple(float(v) for v in value)
    if prop.type == 'STRING':
        if not isinstance(value, str):
            raise UsageError(f"{key} must be text; got {shown}")
        check_text(key, value)
    elif prop.type == 'BOOLEAN':
        if not isinstance(value, bool):
            raise UsageError(f"{key} must be true or false; got {shown}")
    elif prop.type == 'INT':
        if isinstance(value, bool) or not isinstance(value, int):
            raise UsageError(f"{key} must be a whole number; got {shown}")
        if not -2**31 <= value < 2**31:
            raise UsageError(f"{key} is out of range; got {shown}")
    elif prop.type == 'FLOAT':
        if not _is_number(value):
            raise UsageError(f"{key} must be a number; got {shown}")
    return value


def check_text(what, text):
    """Refuse text Blender cannot hold: a NUL (Blender cuts the text there) or an unpaired surrogate."""
    if "\x00" in text:
        raise UsageError(f"{what} holds a NUL character")
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise UsageError(f"{what} is not valid text (an unpaired surrogate)") from None


def _is_number(value):
    return not isinstance(value, bool) and isinstance(value, (int, float))


def object_names(texts, what="objects"):
    """The names an ``objects`` value stands for: ``"*"`` (every mesh), a comma-separated text, a list
    of such texts; each text read as the ``objects`` property reads it (an exact name wins)."""
    if isinstance(texts, str):
        texts = [texts]
    if not isinstance(texts, list) or not all(isinstance(text, str) for text in texts):
        raise UsageError(f"{what} must be \"*\", a comma-separated text or a list of names;"
                         f" got {json.dumps(texts)[:60]}")
    names = []
    for text in texts:
        check_text(what, text)
        if text.strip() == "*":
            names += [ob.name for ob in bpy.data.objects if ob.type == 'MESH']
            continue
        try:
            parsed = _common.parse_names(text)
        except _common.OperatorInputError as error:
            if text not in bpy.data.objects:
                raise UsageError(str(error)) from None
            parsed = [text]
        if text in bpy.data.objects and any(name not in bpy.data.objects for name in parsed):
            parsed = [text]
        names += parsed
    return list(dict.fromkeys(names))


def check_names_exist(names):
    missing = [name for name in names if name not in bpy.data.objects]
    if missing:
        raise BakeError(f"no object named {', '.join(map(repr, missing))} in {_cli.scene_label()}")


def parse_frames(text, what="--frames"):
    """(first, last) of ``"FIRST-LAST"`` or of one frame ``"N"`` (negative frames allowed)."""
    body = text.strip()
    for index in range(1, len(body)):
        if body[index] == "-":
            first, last = body[:index], body[index + 1:]
            break
    else:
        first = last = body
    try:
        return int(first), int(last)
    except ValueError:
        raise UsageError(f"{what} must be FIRST-LAST (whole frame numbers, e.g. 1-250); got {text!r}") from None


class OperatorCommand:
    """A command that calls one operator with the settings given, then saves the scene."""

    scene_help = None

    def __init__(self, name, operator, help, settings, fixed=None, frames=False, summary=None):
        self.name, self.operator_name, self.help = name, operator, help
        self.settings, self.fixed = settings, dict(fixed or {})
        self.frames, self.summary_text = frames, summary

    @property
    def operator(self):
        return getattr(bpy.ops.animtools, self.operator_name)

    def add_arguments(self, parser):
        for setting in self.settings:
            # Property names are kept apart from the run's own options (--output is not `output`).
            arguments = dict(dest=PROPERTY_DEST + setting.key, help=setting.help, default=None)
            if setting.kind in ("flag", "unflag"):
                parser.add_argument(*setting.flags, action="store_const", const=setting.kind == "flag",
                                    **arguments)
            elif setting.kind == "choice":
                choices = [identifier.lower() for identifier in enum_identifiers(self.operator, setting.key)]
                parser.add_argument(*setting.flags, type=str.lower, choices=choices, **arguments)
            elif setting.kind == "vector":
                parser.add_argument(*setting.flags, type=float, nargs=3, metavar=("X", "Y", "Z"), **arguments)
            elif setting.kind == "names":
                parser.add_argument(*setting.flags, nargs="+", action="extend", metavar="NAMES", **arguments)
            else:
                metavar = setting.metavar or setting.flags[0].lstrip("-").upper().replace("-", "_")
                parser.add_argument(*setting.flags, type=setting.type, metavar=metavar, **arguments)
        if self.frames:
            parser.add_argument("--frames", help="FIRST-LAST: the frame range (instead of --start and --end)")

    def spec_keys(self):
        return sorted(set(operator_properties(self.operator)) - set(self.fixed))

    def properties(self, options, spec):
        """The operator's properties from the spec and the options (options win)."""
        known = self.spec_keys()
        unknown = sorted(set(spec) - set(known))
        if unknown:
            raise UsageError(f"unknown {self.name} setting(s) {unknown}; known: {known}")
        by_key = {setting.key: setting for setting in self.settings}
        properties = {}
        for key, value in spec.items():
            if by_key.get(key) is not None and by_key[key].kind == "names":
                properties[key] = value
            else:
                properties[key] = check_setting(self.operator, key, value)
        for setting in self.settings:
            value = getattr(options, PROPERTY_DEST + setting.key, None)
            if value is None:
                continue
            if setting.kind == "choice":
                value = value.upper()
            elif setting.kind == "vector":
                value = tuple(value)
            properties[setting.key] = value
        if self.frames and options.frames is not None:
            if any(getattr(options, PROPERTY_DEST + key, None) is not None for key in ("frame_start", "frame_end")):
                raise UsageError("give --frames or --start/--end, not both")
            properties["frame_start"], properties["frame_end"] = parse_frames(options.frames)
        for setting in self.settings:
            if setting.required and setting.key not in properties:
                raise UsageError(f"the following arguments are required: {setting.flags[0]}"
                                 + (" (or --frames)" if setting.key == "frame_end" and self.frames else ""))
        properties.update(self.fixed)
        return properties

    def resolve_names(self, properties):
        """Object names made exact and checked against the scene (the scene is open)."""
        for setting in self.settings:
            if setting.key not in properties:
                continue
            if setting.kind == "names":
                names = object_names(properties[setting.key], setting.key)
                if not names:
                    raise BakeError(f"no objects to bake in {_cli.scene_label()}")
                check_names_exist(names)
                properties[setting.key] = _common.format_names(names)
            elif setting.kind == "name":
                check_names_exist([properties[setting.key]])
        return properties

    def adjust(self, properties):
        """Settings that follow from others (a command may override)."""
        return properties

    def value(self, properties, key):
        return properties[key] if key in properties else default_of(self.operator, key)

    def summary(self, properties):
        return self.summary_text(self, properties) if self.summary_text else f"ran {self.name}"

    def run(self, options, spec, progress):
        properties = self.properties(options, spec)
        scene = _cli.open_scene(options.scene)
        output = _cli.output_path(options, scene)
        _cli.check_output(output, options.make_folders)
        properties = self.adjust(self.resolve_names(properties))
        progress.fraction(0.05)
        progress.status(f"{self.name}: baking")
        with progress.following(0.05, 0.9):
            _cli.run_operator(self.operator, **properties)
        if _common.cancel_requested():
            raise _cli.Interrupted()
        progress.status(f"{self.name}: saving {output}")
        _cli.save_blend(output)
        return f"{self.summary(properties)}; saved {output}"


class DynamicsCommand(OperatorCommand):
    def adjust(self, properties):
        # A frame range given means that range, not the scene's.
        if ("frame_start" in properties or "frame_end" in properties) and "use_scene_range" not in properties:
            properties["use_scene_range"] = False
        if "step" in properties and "step_mode" not in properties:
            properties["step_mode"] = 'STEP'
        return properties


class IKCommand(OperatorCommand):
    def adjust(self, properties):
        armature = bpy.data.objects[properties["armature"]]
        bpy.context.view_layer.objects.active = armature
        return properties


def _frames_text(command, properties):
    return f"{command.value(properties, 'frame_start')}-{command.value(properties, 'frame_end')}"


def _count(properties, singular, plural=None):
    return _common.count_noun(len(_common.parse_names(properties["objects"])), singular, plural)


def _slerp_summary(command, properties):
    name = properties["object"]
    return f"keyed rotation of {name!r} over frames {_frames_text(command, properties)}"


def _path_summary(command, properties):
    name, kind = properties["object"], command.value(properties, "kind").lower()
    return f"keyed {name!r} along a {kind} path over frames {_frames_text(command, properties)}"


def _ik_summary(command, properties):
    armature, target = properties["armature"], properties["target"]
    return f"keyed the joints of {armature!r} reaching {target!r} over {_frames_text(command, properties)}"


NOISE_SETTINGS = [
    Setting("--amplitude", "amplitude", type=float, help="largest displacement"),
    Setting("--frequency", "frequency", type=float, help="noise cells per unit"),
    Setting("--octaves", "octaves", type=int),
    Setting("--mode", "mode", "choice"),
    Setting("--seed", "seed", type=int),
    Setting("--speed", "speed", type=float, help="time cells per frame"),
    Setting("--loop-period", "loop_period", type=int, help="frames (0: no loop)"),
    Setting("--start", "frame_start", type=int, help="first frame"),
    Setting("--end", "frame_end", type=int, help="last frame"),
]

COMMANDS = {command.name: command for command in [
    OperatorCommand(
        "slerp", "bake_slerp", "key a rotation turning to a target's orientation (B.3.4)", [
            Setting("--object", "object", "name", required=True, help="object to animate"),
            Setting("--target", "target", "name", required=True, help="object whose orientation is reached"),
            Setting("--start", "frame_start", type=int, help="first frame (default 1)"),
            Setting("--end", "frame_end", type=int, required=True, help="last frame"),
            Setting("--long-way", "shortest_path", "unflag", help="turn the long way round"),
        ], summary=_slerp_summary),
    OperatorCommand(
        "path", "spline_path", "key an object along a spline through other objects (B.5, B.8.1)", [
            Setting("--points", "objects", "names", required=True, help="object names, in path order"),
            Setting("--object", "object", "name", required=True, help="object to move along the path"),
            Setting("--kind", "kind", "choice", help="the spline (default catmull_rom)"),
            Setting("--closed", "closed", "flag", help="join the last point back to the first"),
            Setting("--start", "frame_start", type=int),
            Setting("--end", "frame_end", type=int, required=True),
            Setting("--timing", "timing", "choice", help="speed along the path (default constant)"),
            Setting("--ease-in", "ease_in", type=float),
            Setting("--ease-out", "ease_out", type=float),
            Setting("--follow", "follow", "flag", help="also key rotation along the tangent"),
        ], fixed={"source": 'OBJECTS'}, summary=_path_summary),
    OperatorCommand(
        "tcb", "tcb_interpolate", "put an object's keys under TCB control; rotations as one quaternion curve (B.5.11, B.3.4)", [
            Setting("--object", "object", "name", required=True, help="object whose action to change"),
            Setting("--tension", "tension", type=float),
            Setting("--continuity", "continuity", type=float),
            Setting("--bias", "bias", type=float),
            Setting("--ease-to", "ease_to", type=float, help="ease into each key (0-1)"),
            Setting("--ease-from", "ease_from", type=float, help="ease out of each key (0-1)"),
            Setting("--rule", "rule", "choice", help="tangents on unevenly spaced keys"),
            Setting("--rotation-tolerance", "rotation_tolerance", type=float,
                    help="largest angle in radians between Blender's playback and the exact rotation curve"),
            Setting("--keep-key-forms", "use_key_forms", "flag",
                    help="keep each rotation key's stored values (-q, whole turns) instead of re-expressing them"),
        ], fixed={"scope": 'ALL'}, summary=lambda c, p: f"put the keys of '{p['object']}' under TCB control"),
    OperatorCommand(
        "noise-transform", "bake_noise_transform", "key noise wobble on objects' transforms (B.6)", [
            Setting("--objects", "objects", "names", required=True, help="objects (names or comma-separated lists)"),
            Setting("--location", "location", type=float, help="largest location offset (0: leave alone)"),
            Setting("--rotation", "rotation", type=float, help="largest rotation offset in radians (0: leave alone)"),
            Setting("--scale", "scale", type=float, help="largest scale offset as a factor (0: leave alone)"),
            *[setting for setting in NOISE_SETTINGS if setting.key != "amplitude"],
        ], frames=True, summary=lambda c, p: f"keyed noise on {_count(p, 'object')} over frames {_frames_text(c, p)}"),
    IKCommand(
        "ik", "dh_solve_ik", "key a DH armature's joints reaching a target over a range (B.4, B.1.2)", [
            Setting("--armature", "armature", "name", required=True),
            Setting("--target", "target", "name", required=True),
            Setting("--start", "frame_start", type=int),
            Setting("--end", "frame_end", type=int, required=True),
            Setting("--position-only", "orientation", "unflag", help="reach the position, ignore orientation"),
            Setting("--tolerance", "tolerance", type=float, help="largest miss that counts as reached"),
            Setting("--restarts", "restarts", type=int, help="random restarts after the first attempt"),
        ], fixed={"bake": True, "keyframe": False}, summary=_ik_summary),
    DynamicsCommand(
        "dynamics", "bake_dynamics", "simulate objects as point masses and key their locations (B.7, B.8)", [
            Setting("--objects", "objects", "names", required=True, help="objects (names or comma-separated lists)"),
            Setting("--start", "frame_start", type=int, help="first frame (default: the scene's range)"),
            Setting("--end", "frame_end", type=int, help="last frame (default: the scene's range)"),
            Setting("--method", "method", "choice", help="the integrator"),
            Setting("--substeps", "substeps", type=int, help="integration steps per frame"),
            Setting("--step", "step", type=float, help="largest step in seconds (instead of --substeps)"),
            Setting("--mass", "mass", type=float, help="mass of objects without an animtools_mass property"),
            Setting("--velocity", "velocity", "vector", help="initial velocity (m/s)"),
            Setting("--gravity", "gravity", "vector", help="acceleration by gravity (m/s^2)"),
            Setting("--stiffness", "stiffness", type=float),
            Setting("--damping", "damping", type=float),
            Setting("--drag", "drag", type=float),
            Setting("--no-ground", "use_ground", "unflag", help="no ground plane"),
            Setting("--ground-height", "ground_height", type=float),
            Setting("--friction", "friction", type=float),
            Setting("--restitution", "restitution", type=float),
        ], frames=True, summary=lambda c, p: f"simulated {_count(p, 'object')} as point masses"),
]}
