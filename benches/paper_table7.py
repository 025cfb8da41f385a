"""Table VII (and the §4.2 Jia comparison) on the reconstructed AUBO-i10 cases.

    python benches/paper_table7.py            # 1000 pairs per case and radius
    python benches/paper_table7.py --n 100    # fewer

For each case and r in {0.005, 0.05} m: success rate and mean/median time of
(1) grid A* end position only, (2) improved A* end position only (flange among obstacles
inflated by flange radius + clearance), (3) posture-adjusted plan without fallback,
(4) full plan with fallback. Every success of (3)/(4) is a validated trajectory.
Then ours vs Jia's joint-space A* on each case's start_q -> goal_q.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

import armplan as ap

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from oracle.capsules import CapsuleChecker, load_capsule_model, self_checked_pairs  # noqa: E402

#: Joint spacing of the independent re-check (rad); the planner validates at 0.005.
RECHECK_STEP_RAD = 0.001
#: Controller period at which the full plans are timed and their executed motion re-checked (s).
TIMED_DT_S = 0.001

PAPER = {"case1": ("100%", "100%", "99.2%", "—", "10.856 s", "3.346 s", "8.142 s"),
         "case2": ("100%", "100%", "99.3%", "—", "11.321 s", "3.125 s", "7.781 s")}


def jerk(x: np.ndarray, s: np.ndarray) -> float:
    """RMS third derivative w.r.t. the normalised path parameter (a smoothness measure)."""
    if len(x) < 5:
        return float("nan")
    u = np.linspace(0, 1, len(x))
    d3 = np.diff(x, n=3, axis=0) / (u[1] - u[0]) ** 3
    return float(np.sqrt(np.mean(np.sum(d3 * d3, axis=1))))


def resample(traj: np.ndarray, n: int = 400) -> np.ndarray:
    step = np.linalg.norm(np.diff(traj, axis=0), axis=1)
    s = np.concatenate([[0], np.cumsum(step)])
    s = s / s[-1] if s[-1] > 0 else np.linspace(0, 1, len(traj))
    u = np.linspace(0, 1, n)
    return np.stack([np.interp(u, s, traj[:, k]) for k in range(traj.shape[1])], axis=1)


def orientation_series(robot: ap.Robot, q: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation
    r = Rotation.from_matrix(robot.fk(q)[:, :3, :3]).as_rotvec()
    return np.unwrap(r, axis=0)


def main() -> None:
    ap_ = argparse.ArgumentParser()
    ap_.add_argument("--n", type=int, default=1000)
    args = ap_.parse_args()
    robot = ap.robots.aubo_i10()
    oracle = load_capsule_model("aubo_i10_capsules.json")
    s_full = ap.PlannerSettings()
    s_nofb = ap.PlannerSettings(use_fallback=False)
    infl = 0.045 + s_full.clearance_m
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
    import os
    print(f"machine: nproc={os.cpu_count()}, CPU {cpu}; python {platform.python_version()}; n={args.n}")
    print("| case | r (m) | method | success | mean time | median time | paper success | paper mean |")
    print("|---|---|---|---|---|---|---|---|")
    for case, c in ap.paper.arm_cases().items():
        scene = c.scene()
        tool_scene = c.scene(inflation=infl)
        checker = CapsuleChecker(oracle, c.obstacles, self_checked_pairs(oracle))
        for r in (0.005, 0.05):
            S, G = ap.paper.table7_queries(case, r, args.n)
            rows: dict[str, list] = {k: [] for k in ("grid", "improved", "posture", "full")}
            invalid, checked, worst = [], 0, np.inf
            timed_checked, worst_timed, lowered = 0, np.inf, 0
            for s, g in zip(S, G):
                a, b = s[:3, 3], g[:3, 3]
                t = time.perf_counter(); res = ap.search.grid_astar(tool_scene, a, b, step=s_full.step_m, goal_tolerance=s_full.goal_tolerance_m)
                rows["grid"].append((res.status == "SUCCESS" if isinstance(res.status, str) else bool(res), time.perf_counter() - t))
                t = time.perf_counter(); res = ap.search.improved_astar(tool_scene, a, b, step=s_full.step_m, goal_tolerance=s_full.goal_tolerance_m)
                rows["improved"].append((res.status == "SUCCESS" if isinstance(res.status, str) else bool(res), time.perf_counter() - t))
                sols = robot.ik(s, q_near=c.start_q)
                q0 = sols[0]
                for key, st in (("posture", s_nofb), ("full", s_full)):
                    t = time.perf_counter(); out = ap.plan(robot, scene, start=q0, goal=g, settings=st)
                    dt = time.perf_counter() - t
                    if out:  # re-checked by the independent oracle, not by the planner's validator
                        clr = checker.check_path(out.trajectory, RECHECK_STEP_RAD)
                        # Judged against the clearance the result states it kept: the requested one,
                        # or half an end's obstacle distance when an end is nearer (README, Clearance).
                        kept = out.stats.clearance_m
                        lowered += key == "full" and kept < st.clearance_m
                        bad = clr.violations(kept)
                        if np.any(out.trajectory < oracle.joint_lower) or np.any(out.trajectory > oracle.joint_upper):
                            bad.append("leaves the URDF joint limits")
                        invalid += [f"{key}: {b}" for b in bad]
                        checked += 1
                        worst = min(worst, float(clr.obstacle_m.min()))
                        if key == "full":
                            # What the robot executes: the timed motion sampled at 1 ms, straight
                            # motions between samples densified to RECHECK_STEP_RAD by the oracle.
                            timed = out.timed(TIMED_DT_S)
                            tclr = checker.check_path(timed.q, RECHECK_STEP_RAD)
                            invalid += [f"timed: {b}" for b in tclr.violations(kept)]
                            timed_checked += 1
                            worst_timed = min(worst_timed, float(tclr.obstacle_m.min()))
                    rows[key].append((bool(out), dt))
            p = PAPER[case]
            for i, (key, name) in enumerate((("grid", "(1) grid A*, end position only"), ("improved", "(2) improved A*, end position only"),
                                             ("posture", "(3) posture adjustment, no fallback"), ("full", "(4) full plan with fallback"))):
                arr = np.array(rows[key], dtype=float)
                succ = arr[:, 0].mean() * 100
                print(f"| {case} | {r} | {name} | {succ:.1f}% | {arr[:, 1].mean() * 1e3:.3f} ms | {np.median(arr[:, 1]) * 1e3:.3f} ms | {p[i]} | {p[4 + i] if i < 3 else '—'} |")
            print(f"|  |  | independent re-check at {RECHECK_STEP_RAD} rad (oracle/capsules.py) of {checked} successes "
                  f"and {timed_checked} timed motions (dt {TIMED_DT_S * 1e3:g} ms), each against the clearance it states "
                  f"({lowered} full plans at a lowered one: an end nearer than {s_full.clearance_m * 1e3:g} mm): "
                  f"{len(invalid)} violations, smallest obstacle clearance {worst:.4f} m (timed {worst_timed:.4f} m) |  |  |  |  |")
            for v in invalid[:10]:
                print(f"    violation: {v}")
    print()
    print("§4.2: ours (full plan) vs Jia's joint-space A* (step 0.1 rad), start_q -> goal_q")
    print("| case | method | time | tool path (m) | joint path (rad) | tool pos. jerk | tool orient. jerk | joint jerk | waypoints |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case, c in ap.paper.arm_cases().items():
        scene = c.scene()
        reps = 20
        t = time.perf_counter()
        for _ in range(reps):
            ours = ap.plan(robot, scene, start=c.start_q, goal=c.goal_q)
        t_ours = (time.perf_counter() - t) / reps
        t = time.perf_counter(); jia = ap.baselines.jia_astar(robot, scene, c.start_q, c.goal_q, step_rad=0.1, settings=ap.PlannerSettings(time_limit_secs=120.0, max_nodes=2_000_000))
        t_jia = time.perf_counter() - t
        for name, res, tt in (("ours", ours, t_ours), ("Jia", jia, t_jia)):
            if not res:
                print(f"| {case} | {name} | {tt * 1e3:.2f} ms | {res.status.name} |  |  |  |  |  |")
                continue
            q = resample(res.trajectory)
            pos = robot.fk(q)[:, :3, 3]
            print(f"| {case} | {name} | {tt * 1e3:.2f} ms | {res.stats.tool_path_length_m:.3f} | {res.stats.joint_path_length_rad:.3f} | "
                  f"{jerk(pos, None):.3g} | {jerk(orientation_series(robot, q), None):.3g} | {jerk(q, None):.3g} | {len(res.q_path)} |")
        print(f"| {case} | ratio Jia/ours |  {t_jia / t_ours:.0f}× |  |  |  |  |  |  |")


if __name__ == "__main__":
    main()
