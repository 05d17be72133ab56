"""Time Robotics Toolbox for Python on the benchmark's inputs (run in .venv/rtb).

    python scripts/rtb_anchor.py fkine|ikine INPUT.npz OUTPUT.npz

Called by ``bench.py``; Robotics Toolbox needs numpy 2, so it cannot share
the bpy environments.  Only the toolbox calls are timed, not the start-up.
"""

import sys
import time

import numpy as np
import roboticstoolbox as rtb
from spatialmath import SE3

ROBOTS = {"puma560": rtb.models.DH.Puma560, "panda": rtb.models.DH.Panda, "ur5": rtb.models.DH.UR5}


def main():
    task, source, destination = sys.argv[1:4]
    data = np.load(source)
    robot = ROBOTS[str(data["robot"])]()
    if task == "fkine":
        start = time.perf_counter()
        poses = robot.fkine(data["q"])
        elapsed = time.perf_counter() - start
        np.savez(destination, seconds=elapsed, poses=np.array([pose.A for pose in poses]))
    else:
        results, seconds = [], []
        for target in data["targets"]:
            start = time.perf_counter()
            solution = robot.ikine_LM(SE3(target, check=False), joint_limits=True, seed=0)
            seconds.append(time.perf_counter() - start)
            results.append((bool(solution.success), solution.q))
        np.savez(destination, seconds=np.array(seconds), success=np.array([s for s, _ in results]),
                 q=np.array([q for _, q in results]))


if __name__ == "__main__":
    main()
