"""Drive the MPO-700 through a discontinuous command sequence and check the joint limits.

Run: python examples/quickstart.py
"""

import swmr

model = swmr.robots.mpo700()
ctrl = swmr.Controller(model, swmr.ControllerParams())
ctrl.reset(steer_angles=[0.0] * model.num_wheels)
plant = swmr.IdealPlant()
measured = plant.reset(model, [0.0] * model.num_wheels)

# Forward, then an instantaneous switch to rotation about the front-left hip, then strafe.
hx, hy = model.hip_positions[0]
commands = [(0.3, 0.0, 0.0)] * 80 + [(0.5 * hy, -0.5 * hx, 0.5)] * 80 + [(0.0, 0.2, 0.0)] * 200
prev_rates = [0.0] * model.num_wheels
worst_rate = worst_accel = 0.0
for twist_des in commands:
    out = ctrl.step(twist_des, (0.0, 0.0, 0.0), measured)
    worst_rate = max(worst_rate, *map(abs, out.steer_rates))
    worst_accel = max(worst_accel, *(abs(a - b) / ctrl.params.dt for a, b in zip(out.steer_rates, prev_rates)))
    prev_rates = out.steer_rates
    measured = plant.step(out.steer_rates, out.drive_rates, ctrl.params.dt)

print(f"final twist      {tuple(round(v, 3) for v in out.twist)} (desired {commands[-1]})")
print(f"max |steer rate|  {worst_rate:.3f} rad/s   (limit {model.steer_rate_max})")
print(f"max |steer accel| {worst_accel:.3f} rad/s^2 (limit {model.steer_accel_max})")
print(f"last status      {out.status}")
