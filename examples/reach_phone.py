"""Synchronise the grasp synthesis with the reaching motion of an arm-hand (the paper's Fig. 8).

    python3 examples/reach_phone.py [OUT.png]

A 3-link arm with two 2-link fingers (the default robot, sized and placed for the object) reaches
for the phone-like outline of Fig. 5 while the contacts are still being synthesised, one control
iteration per 10 ms sampling time; the fingertips pursue the moving contacts with the reaching law
of eq. (23)-(28). The sequential baseline synthesises first, then reaches. The figure shows the
scene, the fingertip errors and V_s of eq. (24) over time.
"""

import sys

import fcgrasp
from fcgrasp.manipulator import reach
from fcgrasp.plots import save_figure
from fcgrasp.plots.manipulator import plot_reach
from fcgrasp.shapes import phone_outline


def main(out="reach_phone.png"):
    contour = fcgrasp.Contour.from_points(phone_outline(), harmonics=32)
    # no start: the reach simulates a few grasps the hand can execute and keeps the fastest
    result = reach(contour, mu=0.364)
    sync, seq = result.synchronised, result.sequential
    g = result.grasp
    print(f"grasp: {g.status}, m = {g.quality:.3f}, opening {g.opening:.3f}, "
          f"{g.iterations} iterations = {sync.synthesis_time_s:.2f} s of synthesis")
    print(f"time to grasp: synchronised {sync.time_to_grasp_s:.2f} s, "
          f"sequential {seq.time_to_grasp_s:.2f} s "
          f"(saved {seq.time_to_grasp_s - sync.time_to_grasp_s:.2f} s)")
    print(f"status: {result.status}; fingertips {result.fingertips_final.round(3).tolist()}")
    save_figure(plot_reach(result), out)
    print(f"figure: {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
