"""Denavit-Hartenberg chains of Parent's Appendix B.4.

A chain is a list of one-degree-of-freedom joints, each revolute or
prismatic, described by four DH parameters (Table B.1).  Two conventions are
supported:

``"modified"`` (Craig; the book's Eq. B.63, see ERRATA)
    the link transform into joint i is ``Tx(a) Rx(alpha) Tz(d) Rz(theta)``,
    with ``a, alpha`` the length and twist of the *previous* link, so joint
    i's axis is the z-axis of frame i.
``"standard"`` (Denavit-Hartenberg, as in Corke's Robotics Toolbox)
    the link transform is ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, so joint i
    turns about the z-axis of frame i-1.

The joint variable ``q`` adds to ``theta`` for a revolute joint and to ``d``
for a prismatic one: the stored ``theta`` (or ``d``) is the joint offset, the
value at ``q = 0``.  ``min``/``max`` bound ``q`` (not ``theta``).  Lengths are
in metres (or any one unit), angles in radians.

World poses are ``base @ A_1(q_1) @ ... @ A_n(q_n)`` for the link frames and
that times ``tool`` for the tool (end-effector) frame.  Matrices act on
column vectors (Eq. B.33), as in :mod:`animtools.maths`.
"""

import csv
import io
import json
import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from .._arrays import as_float_array, describe
from ..errors import InvalidInputError

__all__ = [
    "CONVENTIONS",
    "JOINT_TYPES",
    "Joint",
    "DHChain",
    "link_transform",
    "planar_arm",
    "ball_and_socket_joints",
    "ball_and_socket_arm",
    "gimbal_locked",
    "from_json",
    "to_json",
    "from_csv",
    "to_csv",
    "PRESETS",
    "MAX_FILE_JOINTS",
]

CONVENTIONS = ("modified", "standard")
JOINT_TYPES = ("revolute", "prismatic")
CSV_COLUMNS = ("name", "type", "a", "alpha", "d", "theta", "min", "max")

#: The most joints the JSON and CSV readers accept unless given ``max_joints``.  Real
#: mechanisms have tens; the limit refuses a hostile or corrupt file before
#: anything is built from it (a 20,000-joint armature takes Blender seconds).
MAX_FILE_JOINTS = 10_000


def _shown(value, limit=60):
    """``value`` for an error message: short, whatever a file or a script put there."""
    return describe(value, limit)


def _convention(value):
    if value not in CONVENTIONS:
        raise InvalidInputError(f"convention must be 'modified' or 'standard', got {_shown(value)}")
    return value


def link_transform(a: npt.ArrayLike, alpha: npt.ArrayLike, d: npt.ArrayLike, theta: npt.ArrayLike,
                   convention: str = "modified") -> np.ndarray:
    """The 4x4 link transform of one DH row (Eq. B.63).

    ``"modified"`` is Eq. B.63 with its first factor read as ``Tx(a_i)``
    (ERRATA): ``M = Tx(a_i) Rx(alpha_i) Tz(d_{i+1}) Rz(theta_{i+1})``, which
    maps points of frame i+1 into frame i.  ``"standard"`` is
    ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``.

    Parameters
    ----------
    a, alpha, d, theta : (...) array_like
        Link length, link twist (radians), link offset and joint angle
        (radians) of the row; the four broadcast against each other.
    convention : {"modified", "standard"}, optional
        Which product of screws the row stands for.

    Returns
    -------
    (..., 4, 4) ndarray
        The homogeneous link transforms, one per broadcast entry.

    Raises
    ------
    InvalidInputError
        If the convention is unknown or a parameter is not numeric or not
        finite.

    Examples
    --------
    A link of length 1 twisted 90 degrees about it, then 0.5 along the new z:

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> m = kinematics.link_transform(1.0, np.pi / 2, 0.5, 0.0)
    >>> print(np.round(m, 6) + 0.0)
    [[ 1.   0.   0.   1. ]
     [ 0.   0.  -1.  -0.5]
     [ 0.   1.   0.   0. ]
     [ 0.   0.   0.   1. ]]
    >>> kinematics.link_transform([0.0, 1.0, 2.0], 0.0, 0.0, 0.0).shape
    (3, 4, 4)
    """
    convention = _convention(convention)
    a = as_float_array(a, "a")
    alpha = as_float_array(alpha, "alpha")
    d = as_float_array(d, "d")
    theta = as_float_array(theta, "theta")
    shape = np.broadcast_shapes(a.shape, alpha.shape, d.shape, theta.shape)
    return _links(*(np.broadcast_to(x, shape) for x in (a, alpha, d, theta)), convention)


def _links(a, alpha, d, theta, convention):
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    zero, one = np.zeros_like(ct), np.ones_like(ct)
    if convention == "modified":
        # Eq. B.63 multiplied out (its last matrix).
        rows = (ct, -st, zero, a,
                ca * st, ca * ct, -sa, -sa * d,
                sa * st, sa * ct, ca, ca * d)
    else:
        rows = (ct, -st * ca, st * sa, a * ct,
                st, ct * ca, -ct * sa, a * st,
                zero, sa, ca, d)
    # One stack writes the 16 entries contiguously; assigning them one by
    # one into a (..., 4, 4) array would stride through memory 16 times.
    return np.stack(rows + (zero, zero, zero, one), axis=-1).reshape(np.shape(ct) + (4, 4))


def _finite_number(value, what):
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be a number, got {_shown(value)}") from None
    except OverflowError:  # an integer beyond float range
        raise InvalidInputError(f"{what} must be finite, got {_shown(value)}") from None
    if isinstance(value, bool):
        raise InvalidInputError(f"{what} must be a number, got {describe(value)}")
    if not math.isfinite(number):
        raise InvalidInputError(f"{what} must be finite, got {describe(number)}")
    return number


def _limit(value, what, unbounded):
    # None (JSON null, an empty CSV cell) means "no limit"; +-inf too, but
    # NaN would make every comparison False and silently disable the check.
    if value is None or (isinstance(value, str) and value.strip() == ""):
        return unbounded
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be a number, got {_shown(value)}") from None
    except OverflowError:  # an integer beyond float range: as unbounded as infinity
        number = math.inf if value > 0 else -math.inf
    if math.isnan(number):
        raise InvalidInputError(f"{what} is NaN")
    return number


@dataclass(frozen=True)
class Joint:
    """One DH row (Table B.1) plus the joint's type, name and limits.

    For a revolute joint ``theta`` is the joint offset and ``q`` is added to
    it; for a prismatic joint ``q`` is added to ``d``.  ``min <= q <= max``;
    infinite limits mean unbounded.  The fields are also the constructor's
    keyword arguments; instances are immutable (see :meth:`replace`).

    Attributes
    ----------
    a : float
        Link length (in the modified convention, of the link leading *to*
        this joint).
    alpha : float
        Link twist in radians, about the same x-axis as ``a``.
    d : float
        Link offset along the joint's z-axis; for a prismatic joint the
        value at ``q = 0``.
    theta : float
        Joint angle about the joint's z-axis in radians; for a revolute
        joint the value at ``q = 0``.
    type : {"revolute", "prismatic"}
        Whether ``q`` turns the joint (adds to ``theta``) or slides it (adds
        to ``d``).
    min, max : float
        Bounds on ``q``; ``-inf``/``inf`` (or None, given to the
        constructor) mean unbounded.
    name : str
        The joint's name; file formats and rigs require it to be unique
        within a chain.

    Raises
    ------
    InvalidInputError
        If the type is unknown, the name is not a string, a DH parameter is
        not a finite number, a limit is NaN, or ``min > max``.

    Examples
    --------
    >>> from animtools import kinematics
    >>> elbow = kinematics.Joint(a=0.5, name="elbow", min=-1.0, max=1.0)
    >>> elbow.type, elbow.a, elbow.max
    ('revolute', 0.5, 1.0)
    >>> elbow.replace(type="prismatic").to_dict()["type"]
    'prismatic'
    """

    a: float = 0.0
    alpha: float = 0.0
    d: float = 0.0
    theta: float = 0.0
    type: str = "revolute"
    min: float = -math.inf
    max: float = math.inf
    name: str = ""

    def __post_init__(self):
        label = f"joint {_shown(self.name)}" if self.name else "joint"
        if self.type not in JOINT_TYPES:
            raise InvalidInputError(f"{label}: type must be 'revolute' or 'prismatic', got {_shown(self.type)}")
        if not isinstance(self.name, str):
            raise InvalidInputError(f"{label}: name must be a string, got {_shown(self.name)}")
        for key in ("a", "alpha", "d", "theta"):
            object.__setattr__(self, key, _finite_number(getattr(self, key), f"{label}: {key}"))
        low = _limit(self.min, f"{label}: min", -math.inf)
        high = _limit(self.max, f"{label}: max", math.inf)
        if low > high:
            raise InvalidInputError(f"{label}: min ({describe(low)}) is greater than max ({describe(high)})")
        if low == math.inf or high == -math.inf:
            raise InvalidInputError(f"{label}: limits [{describe(low)}, {describe(high)}] admit no value")
        object.__setattr__(self, "min", low)
        object.__setattr__(self, "max", high)

    def replace(self, **changes: object) -> "Joint":
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            New values of fields, by name.

        Returns
        -------
        Joint
            The changed copy; this joint is left as it is.
        """
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """The joint as the JSON object of the table format.

        Returns
        -------
        dict
            Keys ``name, type, a, alpha, d, theta`` and, where finite,
            ``min`` and ``max``.
        """
        out = {"name": self.name, "type": self.type, "a": self.a, "alpha": self.alpha,
               "d": self.d, "theta": self.theta}
        if math.isfinite(self.min):
            out["min"] = self.min
        if math.isfinite(self.max):
            out["max"] = self.max
        return out

    @classmethod
    def from_dict(cls, data: dict, index: int = 0) -> "Joint":
        """A joint from its JSON object (see :meth:`to_dict`).

        Stricter than the constructor, as befits a file: the parameters and
        limits must be numbers (not text that looks like one), the name and
        type text.

        Parameters
        ----------
        data : dict
            The object; missing keys take the field defaults, and a null
            name or limit counts as missing.
        index : int, optional
            The joint's position in its table; it only labels error messages.

        Returns
        -------
        Joint

        Raises
        ------
        InvalidInputError
            If ``data`` is not a dict, has an unknown key or a value of the
            wrong kind, or makes an invalid joint.
        """
        if not isinstance(data, dict):
            raise InvalidInputError(f"joint {index} must be a JSON object, got {type(data).__name__}")
        unknown = set(data) - set(CSV_COLUMNS)
        if unknown:
            # A misspelt key ("offset", "alpha_deg") would otherwise be dropped unnoticed.
            raise InvalidInputError(f"joint {index} has unknown key(s) {_shown_keys(unknown)};"
                                    f" allowed: {list(CSV_COLUMNS)}")
        # Missing keys take the Joint defaults: revolute, zero, unbounded;
        # a null name or limit means the same as a missing one (a null DH
        # parameter is an error).
        kwargs = {key: data[key] for key in CSV_COLUMNS
                  if key in data and not (data[key] is None and key in ("name", "min", "max"))}
        for key, value in kwargs.items():
            if key in ("name", "type"):
                wanted, ok = "text", isinstance(value, str)
            else:
                wanted, ok = "a number", isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
            if not ok:
                raise InvalidInputError(f"joint {index}: {key} must be {wanted}, got {_shown(value)}")
        try:
            return cls(**kwargs)
        except InvalidInputError as exc:
            raise InvalidInputError(f"joint {index}: {exc}") from None


def _shown_keys(keys):
    keys = sorted(keys, key=str)
    listed = ", ".join(_shown(key, 30) for key in keys[:8])
    return f"[{listed}{', ...' if len(keys) > 8 else ''}]"


def _valid_text(value, what):
    # An unpaired surrogate (JSON "\ud800") is not text any file or Blender can hold.
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise InvalidInputError(f"{what} {_shown(value)} is not valid Unicode (an unpaired surrogate)") from None


def _checked_file_joints(joints, label):
    """``joints`` as a tuple after the checks a file needs: valid, distinct names."""
    first = {}
    for i, joint in enumerate(joints):
        _valid_text(joint.name, f"{label(i)}: name")
        if not joint.name:
            continue
        if joint.name in first:
            # Joints are selected by name (joint_indices), and a rig names a bone after each.
            raise InvalidInputError(f"{label(first[joint.name])} and {label(i)} are both named {_shown(joint.name)};"
                                    " joint names must be unique")
        first[joint.name] = i
    return tuple(joints)


def _too_many_joints(count, max_joints, what):
    return InvalidInputError(f"{what} has {count} joints; at most {max_joints} are read (max_joints)")


def _file_matrix(value, what):
    """A 4x4 matrix from its JSON form, a list of four rows of four numbers (None: identity)."""
    if value is None:
        return np.eye(4)
    if isinstance(value, np.ndarray):
        return value  # from a caller, not a file: DHChain checks it
    if not (isinstance(value, (list, tuple)) and len(value) == 4
            and all(isinstance(row, (list, tuple)) and len(row) == 4 for row in value)):
        raise InvalidInputError(
            f"{what} must be a 4x4 matrix (a list of four rows of four numbers), got {_shown(value)}")
    rows = []
    for i, row in enumerate(value):
        for j, number in enumerate(row):
            if not isinstance(number, numbers.Real) or isinstance(number, (bool, np.bool_)):
                raise InvalidInputError(f"{what}[{i}][{j}] must be a number, got {_shown(number)}")
        try:
            rows.append([float(number) for number in row])
        except OverflowError:
            raise InvalidInputError(f"{what} row {i} has a number beyond float range") from None
    return np.array(rows)  # DHChain checks that it is finite and homogeneous


def _rigid_4x4(value, name):
    m = as_float_array(value, name, trailing=(4, 4))
    if m.shape != (4, 4):
        raise InvalidInputError(f"{name} must be one 4x4 matrix, got shape {m.shape}")
    if not np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise InvalidInputError(f"{name} must be a homogeneous transform with last row [0, 0, 0, 1], got {m[3].tolist()}")
    m = m.copy()
    m.setflags(write=False)
    return m


def _identity():
    m = np.eye(4)
    m.setflags(write=False)
    return m


def _csv_rows(text, max_joints):
    """The non-blank rows of CSV ``text``, header first; at most ``max_joints`` after it."""
    reader = csv.reader(io.StringIO(text.removeprefix("\ufeff"), newline=""))
    rows = []
    try:
        for row in reader:
            if any(cell.strip() for cell in row):
                rows.append(row)
                if len(rows) > max_joints + 1:
                    raise _too_many_joints(f"more than {max_joints}", max_joints, "the CSV table")
    except csv.Error as exc:
        raise InvalidInputError(f"CSV DH table cannot be read at line {reader.line_num}: {exc}") from None
    if not rows:
        raise InvalidInputError("CSV DH table is empty")
    return rows


def _csv_header(row):
    """The column names of a CSV header row, each known and named once."""
    header = [cell.strip() for cell in row]
    missing = [c for c in ("a", "alpha", "d", "theta") if c not in header]
    unknown = [c for c in header if c not in CSV_COLUMNS]
    if missing or unknown:
        raise InvalidInputError(
            f"CSV header must name columns from {list(CSV_COLUMNS)} including a, alpha, d, theta;"
            f" missing {missing}, unknown {_shown_keys(unknown)}")
    repeated = sorted({c for c in header if header.count(c) > 1})
    if repeated:
        raise InvalidInputError(f"CSV header names column(s) {repeated} more than once")
    return header


def _csv_joint(header, row, index):
    """The joint of CSV row ``index + 1`` (the header is row 0); empty cells take the defaults."""
    if len(row) != len(header):
        raise InvalidInputError(f"CSV row {index + 1} has {len(row)} cells, the header {len(header)}")
    cells = dict(zip(header, row))
    record = {"name": cells.get("name", ""), "type": cells.get("type", "").strip() or "revolute"}
    for key in ("a", "alpha", "d", "theta", "min", "max"):
        cell = cells.get(key, "").strip()
        if cell:
            try:
                record[key] = float(cell)
            except ValueError:
                raise InvalidInputError(
                    f"CSV row {index + 1}: {key} must be a number, got {_shown(cell)}") from None
    try:
        return Joint.from_dict(record, index)
    except InvalidInputError as exc:
        raise InvalidInputError(f"CSV row {index + 1}: {str(exc).removeprefix(f'joint {index}: ')}") from None


@dataclass(frozen=True, eq=False)
class DHChain:
    """A serial chain of DH joints with a base and a tool transform (B.4).

    World poses are ``base @ A_1(q_1) @ ... @ A_n(q_n)`` for the link
    frames and that times ``tool`` for the tool (end-effector) frame.  The
    fields are also the constructor's arguments.  Instances are immutable
    and compare (and hash) by value; :meth:`replace` returns a changed copy.

    Attributes
    ----------
    joints : tuple of Joint
        The rows of the table, at least one (a single :class:`Joint` or any
        iterable of them is accepted and stored as a tuple).
    convention : {"modified", "standard"}
        How the rows are read (see :func:`link_transform`).
    base : (4, 4) ndarray
        Maps frame 0 into the world (the chain's parent space); identity by
        default.  Stored as a read-only float64 array.
    tool : (4, 4) ndarray
        Maps the tool frame into frame n; identity by default.  Stored as a
        read-only float64 array.
    name : str
        A label, written to and read from JSON tables.

    Raises
    ------
    InvalidInputError
        If there is no joint, a joint is not a :class:`Joint`, the
        convention is unknown, ``base`` or ``tool`` is not one homogeneous
        4x4 transform, or the name is not a string.

    Examples
    --------
    A two-link planar arm, links of 1 and 0.5 (the second in the tool):

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> tool = np.eye(4)
    >>> tool[0, 3] = 0.5
    >>> arm = kinematics.DHChain(
    ...     (kinematics.Joint(name="shoulder"), kinematics.Joint(a=1.0, name="elbow")), tool=tool)
    >>> arm.n, arm.convention
    (2, 'modified')
    >>> print(np.round(arm.tool_pose([np.pi / 2, -np.pi / 2])[:3, 3], 6) + 0.0)
    [0.5 1.  0. ]
    """

    joints: tuple
    convention: str = "modified"
    base: np.ndarray = field(default_factory=_identity)
    tool: np.ndarray = field(default_factory=_identity)
    name: str = ""

    def __post_init__(self):
        joints = tuple(self.joints) if not isinstance(self.joints, Joint) else (self.joints,)
        if not joints:
            raise InvalidInputError("a DH chain needs at least one joint; the table is empty")
        for i, joint in enumerate(joints):
            if not isinstance(joint, Joint):
                raise InvalidInputError(f"joint {i} must be a Joint, got {type(joint).__name__}")
        object.__setattr__(self, "joints", joints)
        object.__setattr__(self, "convention", _convention(self.convention))
        object.__setattr__(self, "base", _rigid_4x4(self.base, "base"))
        object.__setattr__(self, "tool", _rigid_4x4(self.tool, "tool"))
        if not isinstance(self.name, str):
            raise InvalidInputError(f"name must be a string, got {_shown(self.name)}")
        # Per-joint parameter columns, so forward() is pure array arithmetic.
        columns = {key: np.array([getattr(j, key) for j in joints]) for key in ("a", "alpha", "d", "theta", "min", "max")}
        columns["prismatic"] = np.array([j.type == "prismatic" for j in joints])
        for value in columns.values():
            value.setflags(write=False)
        object.__setattr__(self, "_columns", columns)

    # --- value semantics -----------------------------------------------------

    def _key(self):
        return (self.joints, self.convention, self.base.tobytes(), self.tool.tobytes(), self.name)

    def __eq__(self, other):
        if not isinstance(other, DHChain):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def replace(self, **changes: object) -> "DHChain":
        """A copy with some fields changed (validated again).

        Parameters
        ----------
        **changes
            New values of fields (``joints``, ``convention``, ``base``,
            ``tool``, ``name``), by name.

        Returns
        -------
        DHChain
            The changed copy; this chain is left as it is.
        """
        return replace(self, **changes)

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return len(self.joints)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits (n,), read-only; ``-inf`` where unbounded."""
        return self._columns["min"]

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits (n,), read-only; ``inf`` where unbounded."""
        return self._columns["max"]

    # --- kinematics ----------------------------------------------------------

    def _q(self, q):
        q = as_float_array(q, "q")
        if q.ndim == 0 or q.shape[-1] != self.n:
            raise InvalidInputError(f"q must have trailing shape ({self.n}) for a {self.n}-joint chain, got shape {q.shape}")
        return q

    def _joint_major_links(self, q):
        # Joint index first: each A_i is then one contiguous (..., 4, 4)
        # block, which batched matmul runs several times faster on.
        q = np.moveaxis(self._q(q), -1, 0)
        c = self._columns
        column = (...,) + (None,) * (q.ndim - 1)
        prismatic = c["prismatic"][column]
        theta = np.where(prismatic, c["theta"][column], c["theta"][column] + q)
        d = np.where(prismatic, c["d"][column] + q, c["d"][column])
        a = np.broadcast_to(c["a"][column], q.shape)
        alpha = np.broadcast_to(c["alpha"][column], q.shape)
        return _links(a, alpha, d, theta, self.convention)

    def link_transforms(self, q: npt.ArrayLike) -> np.ndarray:
        """The n link transforms ``A_i(q_i)`` of Eq. B.63 (or standard DH).

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.

        Returns
        -------
        (..., n, 4, 4) ndarray
            ``A_i`` maps frame i into frame i-1.

        Raises
        ------
        InvalidInputError
            If ``q`` does not have trailing shape (n,) or is not finite.
        """
        return np.moveaxis(self._joint_major_links(q), 0, -3)

    def forward(self, q: npt.ArrayLike, with_tool: bool = False) -> np.ndarray:
        """Forward kinematics: world poses of the link frames 0..n.

        Frame 0 is ``base``; frame i is ``base A_1 ... A_i``.  In the modified
        convention joint i turns about frame i's z-axis, in the standard
        one about frame i-1's.

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables (radians for revolute joints, lengths for
            prismatic ones); limits are not enforced here.
        with_tool : bool, optional
            Append the tool frame ``frame_n @ tool``.

        Returns
        -------
        (..., n+1, 4, 4) ndarray
            The frames, or (..., n+2, 4, 4) with ``with_tool``.

        Raises
        ------
        InvalidInputError
            If ``q`` does not have trailing shape (n,) or is not finite.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import kinematics
        >>> arm = kinematics.planar_arm([1.0, 0.5])
        >>> frames = arm.forward([np.pi / 2, 0.0])
        >>> frames.shape
        (3, 4, 4)
        >>> print(np.round(frames[-1, :3, 3], 6) + 0.0)
        [0. 1. 0.]
        >>> arm.forward(np.zeros((10, 2)), with_tool=True).shape
        (10, 4, 4, 4)
        """
        links = self._joint_major_links(q)
        batch = links.shape[1:-2]
        frames = np.empty(batch + (self.n + 1 + bool(with_tool), 4, 4))
        frames[..., 0, :, :] = self.base
        current = self.base
        for i in range(self.n):
            current = current @ links[i]
            frames[..., i + 1, :, :] = current
        if with_tool:
            frames[..., -1, :, :] = current @ self.tool
        # Products of exact [0, 0, 0, 1] rows stay exact; reset them anyway
        # so that a frame never carries rounding in its projective row.
        frames[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
        return frames

    def tool_pose(self, q: npt.ArrayLike) -> np.ndarray:
        """World pose of the tool frame, ``base A_1 ... A_n tool``.

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.

        Returns
        -------
        (..., 4, 4) ndarray
            The tool poses.

        Raises
        ------
        InvalidInputError
            If ``q`` does not have trailing shape (n,) or is not finite.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import kinematics
        >>> arm = kinematics.planar_arm([1.0, 0.5])
        >>> print(np.round(arm.tool_pose([0.0, np.pi / 2])[:3, 3], 6) + 0.0)
        [1.  0.5 0. ]
        """
        return self.forward(q, with_tool=True)[..., -1, :, :]

    def jacobian(self, q: npt.ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the tool frame's origin (B.1.2, B.4).

        Rows 0-2 are the linear velocity of the tool point, rows 3-5 the
        angular velocity, both in world (base-parent) coordinates, per unit
        joint rate.  A revolute joint with world axis z through p gives
        ``[z x (p_tool - p); z]``, a prismatic one ``[z; 0]``.  The angular
        rows assume ``base`` is a rigid motion.

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.

        Returns
        -------
        (..., 6, n) ndarray
            Column i is the tool's velocity twist per unit rate of joint i.

        Raises
        ------
        InvalidInputError
            If ``q`` does not have trailing shape (n,) or is not finite.

        Examples
        --------
        Stretched out along x, both joints of a planar arm move the hand
        along y, the shoulder three times as fast as the elbow:

        >>> import numpy as np
        >>> from animtools import kinematics
        >>> arm = kinematics.planar_arm([1.0, 0.5])
        >>> print(np.round(arm.jacobian([0.0, 0.0]), 6) + 0.0)
        [[0.  0. ]
         [1.5 0.5]
         [0.  0. ]
         [0.  0. ]
         [0.  0. ]
         [1.  1. ]]
        """
        frames = self.forward(q, with_tool=True)
        # Joint i's axis is the z-axis of frame i (modified: the link
        # transform ends in Rz Tz) or of frame i-1 (standard: it starts so).
        axis_frames = frames[..., 1:-1, :, :] if self.convention == "modified" else frames[..., :-2, :, :]
        z = axis_frames[..., :3, 2]
        origin = axis_frames[..., :3, 3]
        tip = frames[..., -1, None, :3, 3]
        r = tip - origin
        linear_revolute = np.stack((z[..., 1] * r[..., 2] - z[..., 2] * r[..., 1],
                                    z[..., 2] * r[..., 0] - z[..., 0] * r[..., 2],
                                    z[..., 0] * r[..., 1] - z[..., 1] * r[..., 0]), axis=-1)
        prismatic = self._columns["prismatic"][:, None]
        linear = np.where(prismatic, z, linear_revolute)
        angular = np.where(prismatic, 0.0, z)
        return np.swapaxes(np.concatenate((linear, angular), axis=-1), -1, -2)

    def within_limits(self, q: npt.ArrayLike) -> np.ndarray:
        """True where every joint variable lies in [min, max].

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.

        Returns
        -------
        (...) ndarray of bool
        """
        q = self._q(q)
        return np.all((q >= self.lower) & (q <= self.upper), axis=-1)

    def clamp(self, q: npt.ArrayLike) -> np.ndarray:
        """``q`` clipped into the joint limits.

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.

        Returns
        -------
        (..., n) ndarray
            Each variable moved to the nearest value within its limits.

        Examples
        --------
        >>> from animtools import kinematics
        >>> arm = kinematics.planar_arm([1.0, 0.5])
        >>> arm = arm.replace(joints=(arm.joints[0].replace(min=-1.0, max=1.0), arm.joints[1]))
        >>> bool(arm.within_limits([2.0, 5.0])), arm.clamp([2.0, 5.0]).tolist()
        (False, [1.0, 5.0])
        """
        return np.clip(self._q(q), self.lower, self.upper)

    def joint_indices(self, joints: str | int | Sequence[str | int] | None = None) -> np.ndarray:
        """Positions of the selected joints in the table.

        Parameters
        ----------
        joints : str, int, sequence of str or int, or None, optional
            Names or indices of joints, or None for all.  A name must match
            exactly one joint; negative indices count from the end; a joint
            may not be selected twice (it would count its axis twice).

        Returns
        -------
        (k,) ndarray of int

        Raises
        ------
        InvalidInputError
            If a name or index selects no joint or a joint twice.

        Examples
        --------
        >>> from animtools import kinematics
        >>> kinematics.planar_arm().joint_indices(["C", 0]).tolist()
        [2, 0]
        """
        if joints is None:
            return np.arange(self.n)
        if isinstance(joints, (str, int, np.integer)):
            joints = (joints,)
        names = [j.name for j in self.joints]
        out = []
        if isinstance(joints, np.ndarray):
            joints = joints.tolist()
        for item in joints:
            if isinstance(item, str):
                if names.count(item) != 1:
                    raise InvalidInputError(f"{names.count(item)} joints are named {describe(item)}; name exactly one")
                out.append(names.index(item))
            elif isinstance(item, (int, np.integer)) and not isinstance(item, (bool, np.bool_)):
                if not -self.n <= item < self.n:
                    raise InvalidInputError(f"joint index {item} is out of range for a {self.n}-joint chain")
                out.append(int(item) % self.n)
            else:
                raise InvalidInputError(f"joints must be names or indices, got {describe(item)}")
        if not out:
            raise InvalidInputError("joints selects no joint")
        if len(set(out)) != len(out):
            raise InvalidInputError(f"joints selects a joint twice: {', '.join(describe(j) for j in joints)}")
        return np.array(out)

    def rotational_rank(self, q: npt.ArrayLike, joints: str | int | Sequence[str | int] | None = None,
                        tolerance: float = 1e-9) -> np.ndarray:
        """Rank of the angular rows of the Jacobian over some joints.

        The angular columns of revolute joints are their unit world axes
        (prismatic columns are zero), so the rank counts how many independent
        directions those joints can turn the tool about at ``q``.
        This is the test for the gimbal lock of B.4.3.

        Parameters
        ----------
        q : (..., n) array_like
            Joint variables.
        joints : str, int, sequence of str or int, or None, optional
            The joints to consider (see :meth:`joint_indices`); None for all.
        tolerance : float, optional
            Singular values at or below it count as zero; for two axes the
            smallest singular value is about the sine of the angle between
            them.

        Returns
        -------
        (...) ndarray of int

        Raises
        ------
        InvalidInputError
            If ``tolerance`` is negative or not finite, or ``q`` or
            ``joints`` is invalid.

        Examples
        --------
        The three axes of the book's ball joint are independent at q = 0:

        >>> import numpy as np
        >>> from animtools import kinematics
        >>> arm = kinematics.PRESETS["ball_and_socket"]
        >>> int(arm.rotational_rank(np.zeros(arm.n), ("B1", "B2", "B3")))
        3
        """
        tolerance = _finite_number(tolerance, "tolerance")
        if tolerance < 0:
            raise InvalidInputError(f"tolerance must not be negative, got {describe(tolerance)}")
        index = self.joint_indices(joints)
        angular = self.jacobian(q)[..., 3:, :][..., index]
        singular = np.linalg.svd(angular, compute_uv=False)
        return np.count_nonzero(singular > tolerance, axis=-1)

    # --- conventions ---------------------------------------------------------

    def converted(self, convention: str) -> "DHChain":
        """The same mechanism in the other DH convention (same tool poses).

        Writing the standard product ``prod Rz(th_i) Tz(d_i) Tx(a_i) Rx(al_i)``
        with the brackets moved gives ``prod Tx(a_{i-1}) Rx(al_{i-1}) Tz(d_i)
        Rz(th_i)`` times ``Tx(a_n) Rx(al_n)``: each joint keeps d and theta
        and takes the previous row's a and alpha; the last row's screw moves
        into the tool.  The reverse moves the first row's into the base.
        Link frames differ between the two; joint axes and the tool do not.

        Parameters
        ----------
        convention : {"modified", "standard"}
            The convention wanted.

        Returns
        -------
        DHChain
            This chain if it is already in ``convention``.

        Raises
        ------
        InvalidInputError
            If the convention is unknown.

        Examples
        --------
        >>> import numpy as np
        >>> from animtools import kinematics
        >>> puma = kinematics.PRESETS["puma560"]
        >>> modified = puma.converted("modified")
        >>> q = np.linspace(-1.0, 1.0, 6)
        >>> modified.convention, bool(np.allclose(modified.tool_pose(q), puma.tool_pose(q)))
        ('modified', True)
        """
        convention = _convention(convention)
        if convention == self.convention:
            return self
        joints = self.joints
        if convention == "modified":
            shifted = [(0.0, 0.0)] + [(j.a, j.alpha) for j in joints[:-1]]
            last = _links(np.float64(joints[-1].a), np.float64(joints[-1].alpha), np.float64(0.0), np.float64(0.0), "modified")
            base, tool = self.base, last @ self.tool
        else:
            shifted = [(j.a, j.alpha) for j in joints[1:]] + [(0.0, 0.0)]
            first = _links(np.float64(joints[0].a), np.float64(joints[0].alpha), np.float64(0.0), np.float64(0.0), "modified")
            base, tool = self.base @ first, self.tool
        new = tuple(j.replace(a=a, alpha=alpha) for j, (a, alpha) in zip(joints, shifted))
        return DHChain(new, convention, base, tool, self.name)

    # --- import / export -----------------------------------------------------

    def to_dict(self) -> dict:
        """The table as a JSON-ready dict (lengths in metres, angles in radians).

        Returns
        -------
        dict
            Keys ``convention``, ``name`` (if not empty), ``joints`` (a list
            of :meth:`Joint.to_dict`), ``base`` and ``tool`` (lists of rows).
        """
        out = {"convention": self.convention}
        if self.name:
            out["name"] = self.name
        out["joints"] = [j.to_dict() for j in self.joints]
        out["base"] = self.base.tolist()
        out["tool"] = self.tool.tolist()
        return out

    def to_json(self, indent: int | None = 2) -> str:
        """The table as a JSON string; floats are written so they read back exactly.

        Parameters
        ----------
        indent : int or None, optional
            Spaces per nesting level, as for :func:`json.dumps`; None writes
            one line.

        Returns
        -------
        str
            The text of :meth:`to_dict`; :meth:`from_json` reads it back.

        Examples
        --------
        >>> from animtools import kinematics
        >>> arm = kinematics.planar_arm([1.0, 0.5])
        >>> text = arm.to_json()
        >>> text.splitlines()[1]
        '  "convention": "modified",'
        >>> kinematics.DHChain.from_json(text) == arm
        True
        """
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_dict(cls, data: dict, *, max_joints: int | None = None) -> "DHChain":
        """A chain from the dict form of the JSON table format (see :meth:`to_dict`).

        Parameters
        ----------
        data : dict
            The table; ``joints`` is required, ``convention`` defaults to
            ``"modified"``, ``base`` and ``tool`` (lists of four rows of
            four numbers) to the identity, ``name`` to ``""``.
        max_joints : int or None, optional
            The most joints accepted; None means :data:`MAX_FILE_JOINTS`.

        Returns
        -------
        DHChain

        Raises
        ------
        InvalidInputError
            For anything wrong with the table: wrong types, unknown keys,
            non-finite numbers, two joints with one name, more than
            ``max_joints`` joints.
        """
        if not isinstance(data, dict):
            raise InvalidInputError(f"a DH table must be a JSON object, got {type(data).__name__}")
        unknown = set(data) - {"convention", "joints", "base", "tool", "name"}
        if unknown:
            raise InvalidInputError(f"DH table has unknown key(s) {_shown_keys(unknown)}")
        if "joints" not in data:
            raise InvalidInputError("DH table has no 'joints' list")
        rows = data["joints"]
        if not isinstance(rows, list):
            raise InvalidInputError(f"'joints' must be a list, got {type(rows).__name__}")
        if not rows:
            raise InvalidInputError("a DH chain needs at least one joint; the table is empty")
        max_joints = MAX_FILE_JOINTS if max_joints is None else max_joints
        if len(rows) > max_joints:
            raise _too_many_joints(len(rows), max_joints, "the DH table")
        joints = _checked_file_joints([Joint.from_dict(row, i) for i, row in enumerate(rows)], lambda i: f"joint {i}")
        name = data.get("name", "")
        name = "" if name is None else name
        if not isinstance(name, str):
            raise InvalidInputError(f"the table's name must be text, got {_shown(name)}")
        _valid_text(name, "the table's name")
        convention = data.get("convention", "modified")
        return cls(joints, _convention(convention), _file_matrix(data.get("base"), "base"),
                   _file_matrix(data.get("tool"), "tool"), name)

    @classmethod
    def from_json(cls, data: str | bytes | bytearray | dict, *, max_joints: int | None = None) -> "DHChain":
        """A chain from a JSON string (or bytes), or from its dict form.

        Parameters
        ----------
        data : str, bytes, bytearray or dict
            The text written by :meth:`to_json` (a leading byte-order mark
            is allowed), or the dict of :meth:`from_dict`.
        max_joints : int or None, optional
            The most joints accepted; None means :data:`MAX_FILE_JOINTS`.

        Returns
        -------
        DHChain

        Raises
        ------
        InvalidInputError
            Whatever is wrong with the text: it is not JSON, is nested too
            deeply, or is not a valid table (see :meth:`from_dict`).

        Examples
        --------
        >>> from animtools import kinematics
        >>> text = '{"joints": [{"name": "hinge"}, {"name": "slide", "type": "prismatic", "a": 0.5}]}'
        >>> chain = kinematics.DHChain.from_json(text)
        >>> [joint.type for joint in chain.joints], chain.joints[1].a
        (['revolute', 'prismatic'], 0.5)
        """
        if isinstance(data, str):
            data = data.removeprefix("\ufeff")
        if isinstance(data, (str, bytes, bytearray)):
            try:
                data = json.loads(data)
            except RecursionError:
                raise InvalidInputError("DH table is not a table: its JSON is nested too deeply") from None
            except ValueError as exc:  # JSONDecodeError, UnicodeDecodeError, a too-long integer
                raise InvalidInputError(f"DH table is not valid JSON: {str(exc)[:200]}") from None
        return cls.from_dict(data, max_joints=max_joints)

    def to_csv(self) -> str:
        """The joint rows as CSV with header ``name,type,a,alpha,d,theta,min,max``.

        Base, tool and convention are not part of the rows; keep them in the
        JSON form or pass them to :meth:`from_csv`.  Unbounded limits are
        empty cells; numbers are written with ``repr`` so they read back exactly.

        Returns
        -------
        str
            The header and one line per joint, each ending in a newline.

        Examples
        --------
        >>> from animtools import kinematics
        >>> print(kinematics.planar_arm([1.0, 0.5]).to_csv(), end="")
        name,type,a,alpha,d,theta,min,max
        A,revolute,0.0,0.0,0.0,0.0,,
        B,revolute,1.0,0.0,0.0,0.0,,
        """
        buffer = io.StringIO()
        # The writer leaves a carriage return in a name unquoted (Python 3.11),
        # and a reader then takes it for the end of the row.
        quoting = csv.QUOTE_ALL if any("\r" in j.name for j in self.joints) else csv.QUOTE_MINIMAL
        writer = csv.writer(buffer, lineterminator="\n", quoting=quoting)
        writer.writerow(CSV_COLUMNS)
        for j in self.joints:
            writer.writerow([j.name, j.type, repr(j.a), repr(j.alpha), repr(j.d), repr(j.theta),
                             repr(j.min) if math.isfinite(j.min) else "",
                             repr(j.max) if math.isfinite(j.max) else ""])
        return buffer.getvalue()

    @classmethod
    def from_csv(cls, text: str, convention: str = "modified", base: npt.ArrayLike | None = None,
                 tool: npt.ArrayLike | None = None, name: str = "", *,
                 max_joints: int | None = None) -> "DHChain":
        """A chain from CSV joint rows (see :meth:`to_csv`) plus the non-row parts.

        Parameters
        ----------
        text : str
            A header naming columns from ``name, type, a, alpha, d, theta,
            min, max`` (``a, alpha, d, theta`` required), then one row per
            joint; empty cells take the :class:`Joint` defaults.  A leading
            byte-order mark is allowed; blank rows are skipped.
        convention : {"modified", "standard"}, optional
            How the rows are read.
        base, tool : (4, 4) array_like or None, optional
            The chain's base and tool transforms; None means identity.
        name : str, optional
            The chain's name.
        max_joints : int or None, optional
            The most rows accepted; None means :data:`MAX_FILE_JOINTS`.

        Returns
        -------
        DHChain

        Raises
        ------
        InvalidInputError
            Whatever the text, the result is a chain or this error (which
            names the row): a cell that is not a number, a row with the
            wrong number of cells, a cell longer than
            ``csv.field_size_limit()``, more than ``max_joints`` rows, two
            joints with one name.

        Examples
        --------
        >>> from animtools import kinematics
        >>> chain = kinematics.DHChain.from_csv("a,alpha,d,theta,max\\n0,0,0,0,1.5\\n1,0,0,0,\\n")
        >>> chain.n, chain.upper.tolist()
        (2, [1.5, inf])
        """
        if not isinstance(text, str):
            raise InvalidInputError(f"CSV text must be a string, got {type(text).__name__}")
        rows = _csv_rows(text, MAX_FILE_JOINTS if max_joints is None else max_joints)
        header = _csv_header(rows[0])
        if not rows[1:]:
            raise InvalidInputError("a DH chain needs at least one joint; the CSV table has no rows")
        joints = [_csv_joint(header, row, i) for i, row in enumerate(rows[1:])]
        joints = _checked_file_joints(joints, lambda k: f"CSV row {k + 1}")
        return cls(joints, convention,
                   np.eye(4) if base is None else base,
                   np.eye(4) if tool is None else tool, name)


def to_json(chain: DHChain, indent: int | None = 2) -> str:
    """The table of ``chain`` as a JSON string (:meth:`DHChain.to_json`).

    Parameters
    ----------
    chain : DHChain
        The chain to write: its rows, convention, base, tool and name.
    indent : int or None, optional
        Spaces per nesting level; None writes one line.

    Returns
    -------
    str
        Text that :func:`from_json` reads back to an equal chain.

    Examples
    --------
    >>> from animtools import kinematics
    >>> text = kinematics.to_json(kinematics.PRESETS["ur5"], indent=None)
    >>> text[:50]
    '{"convention": "standard", "name": "UR5", "joints"'
    """
    return chain.to_json(indent)


def from_json(data: str | bytes | bytearray | dict, *, max_joints: int | None = None) -> DHChain:
    """A chain from a JSON string, bytes or dict (:meth:`DHChain.from_json`).

    Parameters
    ----------
    data : str, bytes, bytearray or dict
        The text written by :func:`to_json` (a leading byte-order mark is
        allowed), or its parsed dict.
    max_joints : int or None, optional
        The most joints accepted; None means :data:`MAX_FILE_JOINTS`.

    Returns
    -------
    DHChain

    Raises
    ------
    InvalidInputError
        Whatever is wrong with the text or the table.

    Examples
    --------
    >>> from animtools import kinematics
    >>> panda = kinematics.PRESETS["panda"]
    >>> kinematics.from_json(kinematics.to_json(panda)) == panda
    True
    >>> kinematics.from_json('{"joints": []}')
    Traceback (most recent call last):
        ...
    animtools.errors.InvalidInputError: a DH chain needs at least one joint; the table is empty
    """
    return DHChain.from_json(data, max_joints=max_joints)


def to_csv(chain: DHChain) -> str:
    """The joint rows of ``chain`` as CSV (:meth:`DHChain.to_csv`).

    Base, tool, convention and name are not part of the rows.

    Parameters
    ----------
    chain : DHChain
        The chain whose rows to write.

    Returns
    -------
    str
        The header ``name,type,a,alpha,d,theta,min,max`` and one line per
        joint; unbounded limits are empty cells.

    Examples
    --------
    >>> from animtools import kinematics
    >>> print(kinematics.to_csv(kinematics.planar_arm([2.0])), end="")
    name,type,a,alpha,d,theta,min,max
    A,revolute,0.0,0.0,0.0,0.0,,
    """
    return chain.to_csv()


def from_csv(text: str, convention: str = "modified", base: npt.ArrayLike | None = None,
             tool: npt.ArrayLike | None = None, name: str = "", *, max_joints: int | None = None) -> DHChain:
    """A chain from CSV joint rows plus the non-row parts (:meth:`DHChain.from_csv`).

    Parameters
    ----------
    text : str
        A header naming columns from ``name, type, a, alpha, d, theta, min,
        max`` (``a, alpha, d, theta`` required), then one row per joint.
    convention : {"modified", "standard"}, optional
        How the rows are read.
    base, tool : (4, 4) array_like or None, optional
        The chain's base and tool transforms; None means identity.
    name : str, optional
        The chain's name.
    max_joints : int or None, optional
        The most rows accepted; None means :data:`MAX_FILE_JOINTS`.

    Returns
    -------
    DHChain

    Raises
    ------
    InvalidInputError
        Whatever is wrong with the text; the message names the row.

    Examples
    --------
    >>> from animtools import kinematics
    >>> puma = kinematics.PRESETS["puma560"]
    >>> kinematics.from_csv(kinematics.to_csv(puma), "standard", name="Puma 560") == puma
    True
    """
    return DHChain.from_csv(text, convention, base, tool, name, max_joints=max_joints)


# --- presets -------------------------------------------------------------------

def _tz(d):
    m = np.eye(4)
    m[2, 3] = d
    return m


def _tx(a):
    m = np.eye(4)
    m[0, 3] = a
    return m


def planar_arm(lengths: Sequence[float] = (1.0, 1.0, 1.0)) -> DHChain:
    """The book's planar arm (Fig. B.29, Table B.3) with any number of links.

    Table B.3 gives joint B the length LA and C the length LB (modified
    rows: each row holds the link leading *to* its joint); the last link's
    length LC, which joins nothing (B.4.4), becomes the tool ``Tx(LC)`` so
    the tool sits at the hand.

    Parameters
    ----------
    lengths : sequence of float, optional
        The link lengths LA, LB, ..., at least one.  The joints are named
        ``A, B, C, ...`` (``J26, J27, ...`` after ``Z``).

    Returns
    -------
    DHChain
        Revolute joints about parallel z-axes, modified convention.

    Raises
    ------
    InvalidInputError
        If there is no length or a length is not a finite number.

    Examples
    --------
    >>> import numpy as np
    >>> from animtools import kinematics
    >>> arm = kinematics.planar_arm([1.0, 0.5, 0.25])
    >>> [joint.name for joint in arm.joints], [joint.a for joint in arm.joints]
    (['A', 'B', 'C'], [0.0, 1.0, 0.5])
    >>> print(np.round(arm.tool_pose(np.zeros(3))[:3, 3], 6) + 0.0)
    [1.75 0.   0.  ]
    """
    lengths = [_finite_number(v, "link length") for v in lengths]
    if not lengths:
        raise InvalidInputError("a planar arm needs at least one link length")
    names = [chr(ord("A") + i) if i < 26 else f"J{i}" for i in range(len(lengths))]
    joints = tuple(Joint(a=a, name=n) for a, n in zip([0.0] + lengths[:-1], names))
    return DHChain(joints, "modified", tool=_tx(lengths[-1]), name="planar arm (Table B.3)")


def ball_and_socket_joints(a: float = 0.0, alpha: float = 0.0, d: float = 0.0, name: str = "B",
                           limits: Sequence[tuple[float | None, float | None]] | None = None, *,
                           middle_offset: float = math.pi / 2) -> tuple[Joint, Joint, Joint]:
    """A ball-and-socket joint as three revolute joints, modified rows (B.4.3).

    The three 1-DOF joints ``name1, name2, name3`` share one point: the links
    between them have zero length and each twists 90 degrees (Fig. B.31,
    Table B.4 with its twists moved down a row for Eq. B.63).  The two
    twists add up to 180 degrees, so with the middle angle at zero the first
    and third axes would be colinear (gimbal lock); the middle joint is
    therefore given a theta offset of ``middle_offset`` (90 degrees, as
    Table B.4's ``90 + theta_B2``), which makes the three axes mutually
    perpendicular at q = 0.

    Parameters
    ----------
    a, alpha, d : float, optional
        The incoming link to the first joint (the row's length, twist and
        offset, as for any modified row).
    name : str, optional
        Prefix of the three joint names.
    limits : sequence of three (min, max) pairs, optional
        Bounds on q of each joint (for the middle joint, q is measured from
        the offset pose); None, or a None bound, means unbounded.
    middle_offset : float, optional
        The middle joint's theta at q = 0, in radians.

    Returns
    -------
    tuple of three Joint

    Raises
    ------
    InvalidInputError
        If the name is not a string, a number is not finite, or ``limits``
        is not three pairs of valid bounds.

    Examples
    --------
    >>> from animtools import kinematics
    >>> hip = kinematics.ball_and_socket_joints(name="hip", limits=[(-1, 1), (None, 0.5), (None, None)])
    >>> [joint.name for joint in hip]
    ['hip1', 'hip2', 'hip3']
    >>> [round(joint.alpha, 6) for joint in hip], [joint.max for joint in hip]
    ([0.0, 1.570796, 1.570796], [1.0, 0.5, inf])
    """
    if not isinstance(name, str):
        raise InvalidInputError(f"name must be a string, got {describe(name)}")
    a, alpha, d, middle_offset = (_finite_number(v, what) for v, what in
                                  ((a, "a"), (alpha, "alpha"), (d, "d"), (middle_offset, "middle_offset")))
    if limits is None:
        bounds = [(None, None)] * 3
    else:
        try:
            bounds = [tuple(pair) for pair in limits]
        except TypeError:
            raise InvalidInputError(f"limits must be three (min, max) pairs, got {describe(limits)}") from None
        if len(bounds) != 3 or any(len(pair) != 2 for pair in bounds):
            raise InvalidInputError(f"limits must be three (min, max) pairs, got {describe(limits)}")
    half_pi = math.pi / 2
    rows = ((a, alpha, d, 0.0), (0.0, half_pi, 0.0, middle_offset), (0.0, half_pi, 0.0, 0.0))
    return tuple(Joint(a=ra, alpha=ral, d=rd, theta=rt, min=low, max=high, name=f"{name}{k + 1}")
                 for k, ((ra, ral, rd, rt), (low, high)) in enumerate(zip(rows, bounds)))


def gimbal_locked(chain: DHChain, q: npt.ArrayLike, joints: str | int | Sequence[str | int] | None = None,
                  tolerance: float = 1e-9) -> np.ndarray:
    """True where the selected revolute joints have lost a rotational DOF (B.4.3).

    Locked means the angular rows of the Jacobian over ``joints`` have rank
    below ``min(3, number of revolute joints selected)``: incrementally
    changing two of them rotates about one axis.  Select the three joints
    of one ball, e.g. ``("B1", "B2", "B3")``, to ask about that ball alone;
    over a whole chain structurally parallel axes (a planar arm) count as
    locked too.

    Parameters
    ----------
    chain : DHChain
        The chain.
    q : (..., n) array_like
        Joint variables.
    joints : str, int, sequence of str or int, or None, optional
        Names or indices of the joints to consider; None for all.
    tolerance : float, optional
        See :meth:`DHChain.rotational_rank`.

    Returns
    -------
    (...) ndarray of bool

    Raises
    ------
    InvalidInputError
        If ``q``, ``joints`` or ``tolerance`` is invalid.

    Examples
    --------
    The book's ball joint locks when its middle angle undoes the 90 degree
    offset, lining up the first and third axes:

    >>> import numpy as np
    >>> from animtools import kinematics
    >>> arm = kinematics.PRESETS["ball_and_socket"]
    >>> ball = ("B1", "B2", "B3")
    >>> bool(kinematics.gimbal_locked(arm, np.zeros(5), ball))
    False
    >>> bool(kinematics.gimbal_locked(arm, [0.0, 0.0, -np.pi / 2, 0.0, 0.0], ball))
    True
    """
    index = chain.joint_indices(joints)
    revolute = sum(chain.joints[i].type == "revolute" for i in index)
    return chain.rotational_rank(q, index, tolerance) < min(3, revolute)


def ball_and_socket_arm(la: float = 1.0, lb: float = 1.0, lc: float = 1.0) -> DHChain:
    """The book's hinge / ball-and-socket / hinge arm (Figs. B.30-B.31, Table B.4).

    Table B.4 lists link lengths per row as Table B.3 does (LA leads to the
    ball joint B1, LB from B3 to the hinge C) but its twists as in Table B.1
    (the twist between a joint and the *next*).  Read that way it matches
    the text: B1-B2 and B2-B3 twist 90 degrees each, so at theta_B2 = 0 the
    first and third ball axes would be colinear, hence B2's 90 degree offset.
    In modified rows the twists therefore move down one row (see
    :func:`ball_and_socket_joints`); the hand's link LC is the tool.

    Parameters
    ----------
    la, lb, lc : float, optional
        Lengths of the upper arm (hinge A to the ball), the forearm (ball
        to hinge C) and the hand (hinge C to the tool).

    Returns
    -------
    DHChain
        Five revolute joints ``A, B1, B2, B3, C``, modified convention.

    Raises
    ------
    InvalidInputError
        If a length is not a finite number.

    Examples
    --------
    >>> from animtools import kinematics
    >>> arm = kinematics.ball_and_socket_arm(0.3, 0.25, 0.1)
    >>> [joint.name for joint in arm.joints]
    ['A', 'B1', 'B2', 'B3', 'C']
    >>> [joint.a for joint in arm.joints], float(arm.tool[0, 3])
    ([0.0, 0.3, 0.0, 0.0, 0.25], 0.1)
    """
    la, lb, lc = (_finite_number(v, name) for v, name in ((la, "la"), (lb, "lb"), (lc, "lc")))
    joints = (Joint(name="A"),) + ball_and_socket_joints(a=la, name="B") + (Joint(a=lb, name="C"),)
    return DHChain(joints, "modified", tool=_tx(lc), name="ball-and-socket arm (Table B.4)")


def _puma560():
    # Unimation Puma 560, standard DH, as rtb.models.DH.Puma560 (Robotics
    # Toolbox for Python 1.5.0): kinematics from Corke & Armstrong-Helouvry,
    # "A search for consensus among model parameters reported for the PUMA
    # 560 robot", ICRA 1994, with the 26.45 inch pedestal included in d1;
    # limits from Wang & Chen, IEEE Trans. RA 7(4) 1991.
    deg, inch = math.pi / 180, 0.0254
    rows = [  # a, alpha, d, lower, upper (degrees)
        (0.0, math.pi / 2, 26.45 * inch, -160, 160),
        (0.4318, 0.0, 0.0, -45, 225),
        (0.0203, -math.pi / 2, 0.15005, -225, 45),
        (0.0, math.pi / 2, 0.4318, -110, 170),
        (0.0, -math.pi / 2, 0.0, -100, 100),
        (0.0, 0.0, 0.0, -266, 266),
    ]
    joints = tuple(Joint(a=a, alpha=al, d=d, min=lo * deg, max=hi * deg, name=f"joint{i + 1}")
                   for i, (a, al, d, lo, hi) in enumerate(rows))
    return DHChain(joints, "standard", name="Puma 560")


def _stanford():
    # Stanford arm (Scheinman), standard DH, as rtb.models.DH.Stanford
    # (Robotics Toolbox 1.5.0), after Paul, "Robot Manipulators" (1981) and
    # Corke's MATLAB mdl_stanford: joint 3 is prismatic with theta = -pi/2.
    deg, inch = math.pi / 180, 0.0254
    joints = (
        Joint(d=0.412, alpha=-math.pi / 2, min=-170 * deg, max=170 * deg, name="joint1"),
        Joint(d=0.154, alpha=math.pi / 2, min=-170 * deg, max=170 * deg, name="joint2"),
        Joint(a=0.0203, theta=-math.pi / 2, type="prismatic", min=12 * inch, max=(12 + 38) * inch, name="joint3"),
        Joint(alpha=-math.pi / 2, min=-170 * deg, max=170 * deg, name="joint4"),
        Joint(alpha=math.pi / 2, min=-90 * deg, max=90 * deg, name="joint5"),
        Joint(min=-170 * deg, max=170 * deg, name="joint6"),
    )
    return DHChain(joints, "standard", name="Stanford arm")


def _ur5():
    # Universal Robots UR5, standard DH, from Universal Robots' published
    # "DH parameters for calculations of kinematics and dynamics" table
    # (d1 = 0.089159; rtb.models.DH.UR5 1.5.0 uses 0.089459 instead), joint
    # ranges +-360 degrees per the UR5 technical specification.
    a = [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0]
    d = [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823]
    alpha = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
    joints = tuple(Joint(a=a[i], alpha=alpha[i], d=d[i], min=-2 * math.pi, max=2 * math.pi,
                         name=f"joint{i + 1}") for i in range(6))
    return DHChain(joints, "standard", name="UR5")


def _panda():
    # Franka Emika Panda, modified (Craig) DH, from Franka's published
    # "Robot and interface specifications" table; joint limits from the same
    # page.  The flange (d = 0.107, no rotation) is the tool; rtb's
    # models.DH.Panda puts it into joint 7's d, which is the same
    # transform because Tz and Rz commute, and adds the hand (Tz(0.103) Rz(-pi/4)).
    a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088]
    d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0]
    alpha = [0.0, -math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, math.pi / 2]
    limits = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698),
              (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
    joints = tuple(Joint(a=a[i], alpha=alpha[i], d=d[i], min=limits[i][0], max=limits[i][1],
                         name=f"joint{i + 1}") for i in range(7))
    return DHChain(joints, "modified", tool=_tz(0.107), name="Franka Panda")


PRESETS = {
    "planar_3r": planar_arm(),
    "ball_and_socket": ball_and_socket_arm(),
    "puma560": _puma560(),
    "stanford": _stanford(),
    "ur5": _ur5(),
    "panda": _panda(),
}
