"""An independent collision checker for armplan's results (issue 13 item 3).

It shares no code with armplan: its own URDF parsing and forward kinematics (xml.etree + numpy),
its own binary-STL reader, the robot's real collision meshes as coal BVHs (coal = FCL's successor)
against the scene's primitives, and the SRDF's ``disable_collisions`` for self-collision.
Nothing here imports armplan.

It lives under tests/ so pytest finds it (``import oracle`` from a test file); benches add
``tests/`` to ``sys.path`` (benches/realistic.py does).

>>> from oracle import check_path
>>> report = check_path(q_path, scene_spec, resolution_rad=0.001)   # doctest: +SKIP
>>> report.ok, report.min_distance_m, report.first_collision       # doctest: +SKIP
"""

from .checker import CheckReport, Collision, MeshChecker, check_path, default_checker
from .scene import Primitive, primitives_from_moveit

__all__ = ["CheckReport", "Collision", "MeshChecker", "Primitive", "check_path", "default_checker",
           "primitives_from_moveit"]
