"""Robots: a 6R serial chain from a URDF, its link capsules and limits, FK, Jacobians and IK.

Conventions: joint vectors ``q`` are in URDF joint order and radians, shape ``(6,)``, batches
``(M, 6)``; poses are 4×4 homogeneous matrices ``world_from_<frame>``; lengths in metres; all
arrays float64, C-order. The numeric work runs in the Rust core.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Mapping, Sequence, Union

import numpy as np

from .. import _core
from .._validate import FloatArray, as_array, as_point, as_pose, as_positive
from ..errors import InvalidInputError

__all__ = ["Capsule", "Robot"]

UrdfSource = Union[str, "PathLike[str]"]
CapsuleSpec = Union["Capsule", Mapping[str, Any]]


@dataclass(frozen=True)
class Capsule:
    """A capsule rigidly attached to a link: the segment ``p0``–``p1`` (each ``(3,)``, metres,
    in the link's own URDF frame) swept by a sphere of ``radius`` (m). ``p0 == p1`` is a sphere."""

    link: str
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        if not isinstance(self.link, str) or not self.link:
            raise InvalidInputError(f"Capsule.link must be a link name, got {self.link!r}")
        object.__setattr__(self, "p0", tuple(float(v) for v in as_point("Capsule.p0", self.p0)))
        object.__setattr__(self, "p1", tuple(float(v) for v in as_point("Capsule.p1", self.p1)))
        object.__setattr__(self, "radius", as_positive("Capsule.radius", self.radius))


def _read_urdf(source: UrdfSource) -> str:
    if isinstance(source, PathLike):
        path = Path(source)
    elif isinstance(source, str):
        if "<" in source:  # XML text; a file path never holds "<"
            return source
        path = Path(source)
    else:
        raise InvalidInputError(f"urdf must be URDF text or a path, got {type(source).__name__}")
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InvalidInputError(f"urdf: cannot read file {str(path)!r}: {exc.strerror}") from exc


def _bound_capsules(core: Any) -> list[Capsule]:
    """The mesh model's bounding capsules as :class:`Capsule` (on the chain link they ride on)."""
    q0 = np.zeros(6)
    frames = core.link_frames(q0)
    world = core.link_capsules(q0)
    out = []
    for k, li in enumerate(core.capsule_links):
        inv = np.linalg.inv(frames[li])
        p0 = inv[:3, :3] @ world[k, 0] + inv[:3, 3]
        p1 = inv[:3, :3] @ world[k, 1] + inv[:3, 3]
        out.append(Capsule(core.link_names[li], tuple(p0), tuple(p1), float(core.capsule_radii[k])))
    return out


def _capsule(name: str, spec: Any, default_link: str | None = None) -> Capsule:
    if isinstance(spec, Capsule):
        return spec
    if isinstance(spec, Mapping):
        try:
            link = spec.get("link", default_link)
            return Capsule(link=link, p0=spec["p0"], p1=spec["p1"], radius=spec["radius"])
        except KeyError as exc:
            raise InvalidInputError(f"{name} is missing key {exc.args[0]!r}: {dict(spec)!r}") from exc
    if default_link is not None and isinstance(spec, (tuple, list)) and len(spec) == 3:
        return Capsule(link=default_link, p0=spec[0], p1=spec[1], radius=spec[2])
    raise InvalidInputError(
        f"{name} must be a Capsule or a mapping with link, p0, p1, radius"
        + (" (or a (p0, p1, radius) tuple)" if default_link is not None else "")
        + f", got {spec!r}"
    )


class Robot:
    """A 6-DOF serial arm: kinematic chain, link capsules and joint limits.

    Build one with :meth:`Robot.from_urdf` or take a built-in from :mod:`armplan.robots`.
    Immutable and safe to share between threads.
    """

    __slots__ = ("_core", "_name", "_capsules", "_meshes")

    def __init__(self, core: _core.Robot, *, name: str = "", capsules: Sequence[Capsule] = ()) -> None:
        self._core = core
        self._name = name
        self._capsules = tuple(capsules)
        self._meshes: list[tuple[str, FloatArray, np.ndarray]] | None = None

    # --- construction -------------------------------------------------------------------

    @classmethod
    def from_urdf(
        cls,
        urdf: UrdfSource,
        *,
        base_link: str | None = None,
        flange_link: str | None = None,
        collision: str | None = None,
        package_dirs: Mapping[str, UrdfSource] | None = None,
        srdf: UrdfSource | bool | None = None,
        tcp: Any = None,
        decomposition: str = "hull",
        acm_samples: int | None = None,
        capsules: Any = None,
        tool_capsules: Any = None,
        world_from_base: Any = None,
        velocity_limits: Any = None,
        acceleration_limits: Any = None,
        disabled_collision_pairs: Sequence[tuple[str, str]] | None = None,
        name: str = "",
    ) -> Robot:
        """Reads a robot from a URDF: the 6R chain and its collision model.

        ``Robot.from_urdf("robot.urdf")`` alone reads every link's ``<collision>`` geometry
        (meshes as convex hulls), the links fixed beyond the flange (sensor, gripper), and the
        allowed-collision matrix of ``robot.srdf`` beside it (or a computed one).

        Parameters
        ----------
        urdf : str or path-like
            URDF text (anything containing ``<``) or the path of a URDF file. The mesh model
            needs the path (mesh files are found relative to its folder).
        base_link, flange_link : str, optional
            End links of the chain (exactly six revolute/continuous joints, fixed joints folded
            in). Found when the URDF has one 6-joint chain: the base is the parent of its first
            joint, the flange ``tool0``/``flange`` fixed to the last joint's link, else that link.
        collision : {"mesh", "capsules"}, optional
            ``"mesh"`` (default for a URDF path without capsules): convex shapes of the ``<collision>``
            elements; each link also gets a bounding capsule (so capsule-based checks stay
            conservative). ``"capsules"``: only the capsules given by ``capsules=`` (meshes never
            loaded).
        package_dirs : mapping of str to path, optional
            ``package://name/...`` resolves to ``package_dirs[name]/...``; then
            ``ROS_PACKAGE_PATH``; then the URDF's folder (``<urdf dir>/name/...``).
        srdf : path, False or None
            MoveIt's SRDF, whose ``disable_collisions`` pairs are not checked. None (default):
            the SRDF of the same stem beside the URDF (``robot.urdf`` → ``robot.srdf``) when
            there is one, else computed; False: computed as MoveIt's setup assistant does
            (adjacent links, rigidly joined links, and pairs in contact in all or none of
            ``acm_samples`` seeded random states, 10 000 by default). See
            :attr:`collision_pairs`.
        tcp : (4, 4) array_like, optional
            ``flange_from_tcp``: FK, IK and goals are then about the tool centre point.
        decomposition : {"hull", "vhacd"}
            Each mesh as its convex hull, or decomposed into convex parts (parry's VHACD).
        acm_samples : int, optional
            Random states of a computed allowed-collision matrix (default 10 000).
        capsules : sequence of Capsule or mappings, or mapping, or path, optional
            Link capsules, each in its link's URDF frame (metres). A mapping or a JSON file in
            the format of the shipped ``*_capsules.json`` (keys ``capsules``, optionally
            ``disabled_self_collision_pairs``, ``joint_velocity_limits_rad_s``,
            ``joint_acceleration_limits_rad_s2``) also supplies those.
        tool_capsules : sequence of Capsule, mappings or ``(p0, p1, radius)``, optional
            Extra capsules in the flange frame (a tool or gripper).
        world_from_base : (4, 4) array_like, optional
            Pose of the base link in the world; identity by default.
        velocity_limits, acceleration_limits : (6,) array_like, optional
            Joint limits in rad/s and rad/s²; default from the capsule file, else the URDF.
        disabled_collision_pairs : sequence of (str, str), optional
            Link pairs never checked against each other (adjacent links never are).

        Raises
        ------
        RobotModelError
            The URDF is malformed or not a 6R chain between the links; the message names the
            joint, its type or the missing link.
        InvalidInputError
            An argument has the wrong shape, a NaN, or names an unknown link.
        """
        for arg, value in (("base_link", base_link), ("flange_link", flange_link)):
            if value is not None and (not isinstance(value, str) or not value):
                raise InvalidInputError(f"{arg} must be a link name, got {value!r}")
        if collision is None:
            is_text = isinstance(urdf, str) and "<" in urdf
            collision = "capsules" if (is_text or capsules is not None or tool_capsules is not None) else "mesh"
        if collision == "mesh":
            return cls._from_description(
                urdf,
                base_link=base_link,
                flange_link=flange_link,
                package_dirs=package_dirs,
                srdf=srdf,
                tcp=tcp,
                decomposition=decomposition,
                acm_samples=acm_samples,
                capsules=capsules,
                tool_capsules=tool_capsules,
                world_from_base=world_from_base,
                velocity_limits=velocity_limits,
                acceleration_limits=acceleration_limits,
                disabled_collision_pairs=disabled_collision_pairs,
                name=name,
            )
        if collision != "capsules":
            raise InvalidInputError(f"collision must be 'mesh' or 'capsules', got {collision!r}")
        mesh_only: dict[str, Any] = {"tcp": tcp, "package_dirs": package_dirs, "srdf": srdf}
        for arg, value in mesh_only.items():
            if value is not None:
                raise InvalidInputError(f"{arg} is for collision='mesh'; the capsule model takes none (got {value!r})")
        xml = _read_urdf(urdf)
        if base_link is None or flange_link is None:
            found_base, found_flange = _core.urdf_discover_chain(xml)
            base_link = found_base if base_link is None else base_link
            flange_link = found_flange if flange_link is None else flange_link
        caps: list[Capsule] = []
        pairs: list[tuple[str, str]] = []
        vel = velocity_limits
        acc = acceleration_limits
        if capsules is not None:
            spec: Any = capsules
            if isinstance(spec, (str, PathLike)):
                try:
                    spec = json.loads(Path(spec).read_text(encoding="utf-8"))
                except (OSError, json.JSONDecodeError) as exc:
                    raise InvalidInputError(f"capsules: cannot read capsule file {str(capsules)!r}: {exc}") from exc
            if isinstance(spec, Mapping):
                if "capsules" not in spec:
                    raise InvalidInputError("capsules mapping must have a 'capsules' list")
                pairs = [tuple(p) for p in spec.get("disabled_self_collision_pairs", [])]  # type: ignore[misc]
                if vel is None:
                    vel = spec.get("joint_velocity_limits_rad_s")
                if acc is None:
                    acc = spec.get("joint_acceleration_limits_rad_s2")
                spec = spec["capsules"]
            caps = [_capsule(f"capsules[{i}]", c) for i, c in enumerate(spec)]
        if tool_capsules is not None:
            caps += [_capsule(f"tool_capsules[{i}]", c, flange_link) for i, c in enumerate(tool_capsules)]
        if disabled_collision_pairs is not None:
            pairs += [tuple(p) for p in disabled_collision_pairs]  # type: ignore[misc]
        for i, p in enumerate(pairs):
            if len(p) != 2 or not all(isinstance(n, str) for n in p):
                raise InvalidInputError(f"disabled_collision_pairs[{i}] must be a pair of link names, got {p!r}")
        p0 = np.array([c.p0 for c in caps], dtype=np.float64).reshape(-1, 3)
        p1 = np.array([c.p1 for c in caps], dtype=np.float64).reshape(-1, 3)
        radii = np.array([c.radius for c in caps], dtype=np.float64)
        core = _core.Robot(
            xml,
            base_link,
            flange_link,
            [c.link for c in caps],
            p0,
            p1,
            radii,
            [(a, b) for a, b in pairs],
            None if vel is None else as_array("velocity_limits", vel, (6,)),
            None if acc is None else as_array("acceleration_limits", acc, (6,)),
            None if world_from_base is None else as_pose("world_from_base", world_from_base),
        )
        return cls(core, name=name, capsules=caps)

    @classmethod
    def _from_description(
        cls,
        urdf: UrdfSource,
        *,
        base_link: str | None,
        flange_link: str | None,
        package_dirs: Mapping[str, UrdfSource] | None,
        srdf: UrdfSource | bool | None,
        tcp: Any,
        decomposition: str,
        acm_samples: int | None,
        capsules: Any,
        tool_capsules: Any,
        world_from_base: Any,
        velocity_limits: Any,
        acceleration_limits: Any,
        disabled_collision_pairs: Any,
        name: str,
    ) -> Robot:
        """The mesh model (see :meth:`from_urdf`)."""
        for arg, value in (
            ("capsules", capsules),
            ("tool_capsules", tool_capsules),
            ("disabled_collision_pairs", disabled_collision_pairs),
        ):
            if value is not None:
                raise InvalidInputError(
                    f"{arg} is for collision='capsules'; the mesh model reads the link geometry and "
                    f"the SRDF (got {value!r})"
                )
        if isinstance(urdf, str) and "<" in urdf:
            raise InvalidInputError(
                "urdf: collision='mesh' needs the URDF's file path (its meshes are found relative to "
                "it), got URDF text; pass the path, or collision='capsules' with capsules="
            )
        if not isinstance(urdf, (str, PathLike)):
            raise InvalidInputError(f"urdf must be URDF text or a path, got {type(urdf).__name__}")
        path = Path(urdf)
        if not path.is_file():
            raise InvalidInputError(f"urdf: no such file {str(path)!r}")
        dirs: list[tuple[str, str]] = []
        for pkg, d in (package_dirs or {}).items():
            if not isinstance(pkg, str) or not isinstance(d, (str, PathLike)):
                raise InvalidInputError(f"package_dirs must map package names to folders, got {pkg!r}: {d!r}")
            dirs.append((pkg, str(d)))
        if srdf is None or srdf is True:
            srdf_arg = "auto"
        elif srdf is False:
            srdf_arg = "compute"
        elif isinstance(srdf, (str, PathLike)):
            srdf_arg = str(srdf)
            if srdf_arg in ("auto", "compute") or not Path(srdf_arg).is_file():
                raise InvalidInputError(f"srdf: no such file {srdf_arg!r}")
        else:
            raise InvalidInputError(f"srdf must be a path, False or None, got {srdf!r}")
        if decomposition not in ("hull", "vhacd"):
            raise InvalidInputError(f"decomposition must be 'hull' or 'vhacd', got {decomposition!r}")
        samples = 10_000 if acm_samples is None else acm_samples
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 0:
            raise InvalidInputError(f"acm_samples must be an int >= 0, got {acm_samples!r}")
        core = _core.robot_from_description(
            str(path),
            base_link=base_link,
            flange_link=flange_link,
            package_dirs=dirs,
            srdf=srdf_arg,
            decomposition=decomposition,
            acm_samples=samples,
            tcp=None if tcp is None else as_pose("tcp", tcp),
            world_from_base=None if world_from_base is None else as_pose("world_from_base", world_from_base),
            velocity_limits=None if velocity_limits is None else as_array("velocity_limits", velocity_limits, (6,)),
            acceleration_limits=(
                None if acceleration_limits is None else as_array("acceleration_limits", acceleration_limits, (6,))
            ),
        )
        caps = _bound_capsules(core)
        return cls(core, name=name or path.stem, capsules=caps)

    @property
    def collision_model(self) -> str:
        """``"mesh"`` (convex shapes of the URDF's collision elements) or ``"capsules"``."""
        return "mesh" if _core.robot_has_collision_model(self._core) else "capsules"

    @property
    def collision_link_names(self) -> list[str]:
        """Links with collision geometry (mesh model), URDF order; empty for capsule robots."""
        return list(_core.robot_collision_link_names(self._core))

    @property
    def collision_pairs(self) -> list[tuple[str, str]]:
        """Link name pairs the validator checks for self-collision: every pair of links with
        geometry not in the allowed-collision matrix (mesh model); for capsule robots the pairs
        of capsules 3+ joint frames apart that are not disabled (their coarse capsules overlap
        at ordinary configurations nearer than that). Computed by the core, which checks them."""
        return [(a, b) for a, b in _core.robot_collision_pairs(self._core)]

    @property
    def allowed_collision_pairs(self) -> list[tuple[str, str, str]]:
        """``(link1, link2, reason)`` never checked (mesh model): SRDF pairs, or ``Adjacent``,
        ``Rigid``, ``Never``, ``Always`` when computed."""
        return [(a, b, r) for a, b, r in _core.robot_allowed_collision_pairs(self._core)]

    @property
    def acm_source(self) -> str | None:
        """``"srdf:<path>"`` or ``"sampled:<n>:<seed>"`` (mesh model), None for capsule robots."""
        src: str | None = _core.robot_acm_source(self._core)
        return src

    def clearance(self, q: Any, scene: Any, *, max_distance_m: float = 0.1) -> list[dict[str, Any]]:
        """Signed distances at ``q`` on the exact shapes (mesh model), within ``max_distance_m``.

        One row per link with an obstacle within reach (its nearest), then one per checked
        self-collision pair within reach: ``{"link", "other_kind" ("obstacle"|"link"),
        "other" (obstacle index or link name), "distance_m" (negative = penetration),
        "point_on_link" (3,), "point_on_other" (3,) (world frame, m), "exact"}`` (``exact``
        False: the distance is a lower bound). Sorted by distance.
        """
        qa = as_array("q", q, (6,))
        core_scene = getattr(scene, "_core", scene)
        rows = _core.robot_state_clearance(self._core, qa, core_scene, float(max_distance_m))
        out = [
            {
                "link": link,
                "other_kind": kind,
                "other": int(other) if kind == "obstacle" else other,
                "distance_m": d,
                "point_on_link": pa,
                "point_on_other": pb,
                "exact": exact,
            }
            for link, kind, other, d, pa, pb, exact in rows
        ]
        out.sort(key=lambda r: r["distance_m"])
        return out

    def with_attached(
        self,
        link: str,
        shapes: Any,
        *,
        touch_links: Sequence[str] = (),
        name: str = "attached",
    ) -> Robot:
        """A copy of this robot holding an object fixed to ``link`` (MoveIt's attached
        collision object: a part in the gripper, a tool).

        Parameters
        ----------
        link : str
            The link the object is fixed to (a collision link or a link of the chain).
        shapes : obstacle or sequence of obstacles
            :class:`~armplan.Box`, :class:`~armplan.Sphere`, :class:`~armplan.Cylinder`,
            :class:`~armplan.Cone` or :class:`~armplan.ConvexPolyhedron` in ``link``'s frame (m);
            each becomes the convex hull of its (conservative) polyhedron.
        touch_links : sequence of str
            Links the object may touch (the fingers holding it); ``link`` itself always may.
        name : str
            The object's name: a collision link of the new robot, in :attr:`collision_pairs`
            and in messages (START_IN_COLLISION names it).

        Every other link and every obstacle is checked against it, as for the robot's own
        links (pairs with links on the same rigid body as ``link`` are allowed: they never
        move relative to it).

        Raises
        ------
        InvalidInputError
            A capsule robot, an unknown link or touch link, no shapes, a half-space, or a
            name that is already a link's.
        """
        from .scene import HalfSpace, Scene, _Shape

        items = [shapes] if isinstance(shapes, _Shape) else list(shapes) if isinstance(shapes, (list, tuple)) else None
        if not items or not all(isinstance(s, _Shape) for s in items):
            raise InvalidInputError(f"shapes must be an obstacle or a non-empty sequence of obstacles, got {shapes!r}")
        if any(isinstance(s, HalfSpace) for s in items):
            raise InvalidInputError(f"shapes: a HalfSpace cannot be attached to a link (it is unbounded), got {shapes!r}")
        if isinstance(touch_links, str) or not all(isinstance(t, str) for t in touch_links):
            raise InvalidInputError(f"touch_links must be a sequence of link names, got {touch_links!r}")
        if not isinstance(link, str) or not isinstance(name, str):
            raise InvalidInputError(f"link and name must be strings, got {link!r}, {name!r}")
        scene = Scene(items)  # type: ignore[arg-type]
        hulls = [np.ascontiguousarray(scene.obstacle_mesh(i)[0], dtype=np.float64) for i in range(len(items))]
        core = _core.robot_with_attached(self._core, link, name, hulls, list(touch_links))
        return Robot(core, name=self._name, capsules=_bound_capsules(core))

    # --- properties ---------------------------------------------------------------------

    @property
    def name(self) -> str:
        """A display name ("aubo_i10", "ur5", or what was given)."""
        return self._name

    @property
    def dof(self) -> int:
        """Number of joints: always 6."""
        return 6

    @property
    def joint_names(self) -> list[str]:
        """URDF names of the six joints, base first."""
        return self._core.joint_names

    @property
    def link_names(self) -> list[str]:
        """URDF names of the chain links, base first, flange last (what ``link_frames`` returns)."""
        return self._core.link_names

    @property
    def joint_limits(self) -> FloatArray:
        """``(6, 2)`` lower and upper position limits, rad (±inf for a continuous joint)."""
        return self._core.joint_limits

    @property
    def velocity_limits(self) -> FloatArray:
        """``(6,)`` joint speed limits, rad/s; ``inf`` where the URDF states none (0 or missing)."""
        return self._core.velocity_limits

    @property
    def acceleration_limits(self) -> FloatArray | None:
        """``(6,)`` joint acceleration limits, rad/s², or None when unknown."""
        return self._core.acceleration_limits

    @property
    def capsules(self) -> tuple[Capsule, ...]:
        """The capsules, link and tool, in link frames (the order of ``link_capsules``)."""
        return self._capsules

    @property
    def capsule_radii(self) -> FloatArray:
        """``(K,)`` capsule radii, m."""
        return self._core.capsule_radii

    @property
    def capsule_links(self) -> list[int]:
        """``K`` indices into ``link_names``: the link each capsule rides on."""
        return self._core.capsule_links

    @property
    def self_collision_ignore(self) -> list[tuple[int, int]]:
        """Capsule index pairs ``(i, j)``, ``i < j``, never checked for self collision."""
        return self._core.self_collision_ignore

    @property
    def world_from_base(self) -> FloatArray:
        """``(4, 4)`` pose of the base link in the world."""
        return self._core.world_from_base

    @property
    def ik_solver(self) -> str:
        """``"analytic"`` (closed form, UR-type arms) or ``"numeric"`` (damped least squares)."""
        return self._core.ik_solver

    @property
    def dh_parameters(self) -> tuple[float, float, float, float, float, float] | None:
        """Fitted UR-style standard-DH lengths ``(d1, a2, a3, d4, d5, d6)`` in m, or None."""
        return self._core.dh_parameters

    # --- kinematics -----------------------------------------------------------------------

    def fk(self, q: Any) -> FloatArray:
        """Flange pose(s) ``world_from_flange``.

        Parameters
        ----------
        q : (6,) or (M, 6) array_like
            Joint angles, rad (outside the limits is allowed).

        Returns
        -------
        (4, 4) or (M, 4, 4) ndarray
        """
        arr = _q_or_batch("q", q)
        return self._core.fk(arr) if arr.ndim == 1 else self._core.fk_batch(arr)

    def link_frames(self, q: Any) -> FloatArray:
        """``(L, 4, 4)`` poses ``world_from_link`` of every chain link (``link_names``) at q ``(6,)``."""
        return self._core.link_frames(_arr("q", q, (6,)))

    @property
    def collision_meshes(self) -> list[tuple[str, FloatArray, np.ndarray]]:
        """What validation judges, as surface meshes for drawing: per collision body ``(name,
        vertices (V, 3) in the body's frame (m), triangles (T, 3) of vertex indices)`` — the mesh
        model's links (their shapes' hulls and primitives) or, for capsule robots, the capsules.
        Made once per robot; poses from :meth:`collision_poses`."""
        if self._meshes is None:
            self._meshes = [(n, v, t.astype(np.int64)) for n, v, t in _core.robot_collision_meshes(self._core)]
        return self._meshes

    def collision_poses(self, q: Any) -> FloatArray:
        """``(B, 4, 4)`` ``world_from_body`` of the bodies of :attr:`collision_meshes` at q ``(6,)``."""
        return _core.robot_collision_poses(self._core, _arr("q", q, (6,)))

    def link_capsules(self, q: Any) -> FloatArray:
        """Capsule end points in the world frame.

        Parameters
        ----------
        q : (6,) or (M, 6) array_like
            Joint angles, rad.

        Returns
        -------
        (K, 2, 3) or (M, K, 2, 3) ndarray
            ``[..., k, 0, :]`` and ``[..., k, 1, :]`` are the ends of capsule ``k`` (m); its
            radius is ``capsule_radii[k]``.
        """
        arr = _q_or_batch("q", q)
        return self._core.link_capsules(arr) if arr.ndim == 1 else self._core.link_capsules_batch(arr)

    def jacobian(self, q: Any, link: int | str | None = None, point: Any = None) -> FloatArray:
        """Geometric Jacobian, world frame.

        Parameters
        ----------
        q : (6,) array_like
            Joint angles, rad.
        link : int or str, optional
            A chain link (index into ``link_names`` or its name). With ``link`` or ``point``
            the result is the ``(3, 6)`` linear-velocity Jacobian of a point on that link
            (the flange when only ``point`` is given); columns of later joints are zero.
        point : (3,) array_like, optional
            The point, world frame (m); the link's origin by default.

        Returns
        -------
        (6, 6) ndarray
            At the flange origin: rows 0-2 linear (m/rad), rows 3-5 angular (rad/rad), when
            neither ``link`` nor ``point`` is given.
        (3, 6) ndarray
            The point Jacobian otherwise.
        """
        qa = _arr("q", q, (6,))
        if link is None and point is None:
            return self._core.jacobian(qa)
        index = self._link_index(link)
        if point is None:
            p = self._core.link_frames(qa)[index, :3, 3].copy()
        else:
            p = _arr("point", point, (3,))
        return self._core.point_jacobian(qa, index, p)

    def manipulability(self, q: Any) -> float:
        """Yoshikawa manipulability ``sqrt(det(J Jᵀ))`` at q ``(6,)``; 0 at a singularity."""
        return self._core.manipulability(_arr("q", q, (6,)))

    def min_singular_value(self, q: Any) -> float:
        """Smallest singular value of the flange Jacobian at q ``(6,)``; 0 at a singularity."""
        return self._core.min_singular_value(_arr("q", q, (6,)))

    def ik(self, world_from_flange: Any, q_near: Any = None) -> FloatArray:
        """All joint solutions for a flange pose, within the joint limits.

        Parameters
        ----------
        world_from_flange : (4, 4) array_like
            Target pose of the flange in the world (rigid: rotation block orthonormal).
        q_near : (6,) array_like, optional
            Solutions are sorted by Euclidean distance to it (to 0 when omitted); it may be
            outside the limits. At a wrist singularity its q6 is kept.

        Returns
        -------
        (S, 6) ndarray
            Up to 8 branches plus their ±2π copies inside the limits, nearest first;
            ``(0, 6)`` when the pose is out of reach.
        """
        t = _arr("world_from_flange", world_from_flange, (4, 4))
        qn = None if q_near is None else _arr("q_near", q_near, (6,))
        return self._core.ik(t, qn)

    def ik_branches(self, world_from_flange: Any, q_near: Any = None) -> FloatArray:
        """Like :meth:`ik` but one solution per branch: the ±2π copy nearest ``q_near``.

        Returns
        -------
        (S, 6) ndarray
            ``S ≤ 8`` for UR-type arms, nearest first; ``(0, 6)`` when out of reach.
        """
        t = _arr("world_from_flange", world_from_flange, (4, 4))
        qn = None if q_near is None else _arr("q_near", q_near, (6,))
        return self._core.ik_branches(t, qn)

    # --- helpers ----------------------------------------------------------------------------

    def _link_index(self, link: int | str | None) -> int:
        names = self.link_names
        if link is None:
            return len(names) - 1
        if isinstance(link, str):
            if link not in names:
                raise InvalidInputError(f"link must name a chain link ({', '.join(names)}), got {link!r}")
            return names.index(link)
        if isinstance(link, (int, np.integer)) and not isinstance(link, bool) and 0 <= int(link) < len(names):
            return int(link)
        raise InvalidInputError(f"link must be a link name or an index in [0, {len(names)}), got {link!r}")

    def __repr__(self) -> str:
        label = self._name or "Robot"
        return (
            f"<{label}: {self.link_names[0]} → {self.link_names[-1]}, {len(self._capsules)} capsules, "
            f"{self.ik_solver} IK>"
        )


def _arr(name: str, value: Any, shape: tuple[int | None, ...]) -> FloatArray:
    """A float64 C-order view/copy of `value` with `shape`'s number of dimensions.

    The fast path for the hot methods: the core checks the exact shape, finiteness and (for
    poses) rigidity itself and names `name` in its InvalidInputError; anything that is not
    even a numeric array of the right rank goes through :func:`as_array` for the same error.
    """
    try:
        raw = np.asarray(value)
        if raw.dtype.kind == "c":  # casting would drop the imaginary part (with a warning)
            return as_array(name, value, shape)
        arr = np.ascontiguousarray(raw, dtype=np.float64)
    except (TypeError, ValueError):
        return as_array(name, value, shape)
    if arr.ndim != len(shape):
        return as_array(name, value, shape)
    return arr


def _q_or_batch(name: str, q: Any) -> FloatArray:
    try:
        ndim = np.ndim(q)
    except (TypeError, ValueError):
        ndim = 1  # ragged input: let as_array report it against the (6,) shape
    return _arr(name, q, (None, 6) if ndim == 2 else (6,))

