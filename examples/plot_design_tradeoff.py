"""Leg lengths against servo torque and walking speed
===================================================

The report's main technical limitation (section 1): longer legs reach further
and walk faster but need more servo torque. This sweeps femur and tibia
lengths (the coxa and body as the default robot's, each design at the
standing height :class:`pentapod_kin.Robot` chooses for it), walks every
design with the gait planner on a ramp of commanded speeds in three headings
(:func:`pentapod_kin.design.design_metrics`, here with 10 s walks instead of
the default 20 s so that the example runs in well under a minute), and plots
the slowest heading's maximum sustained speed against the peak joint torque
over the walks. The Pareto front joins the designs no other beats on both; vertical
lines are the stall torques of common hobby servos (manufacturers' datasheet
figures as commonly published, :data:`pentapod_kin.design.SERVOS`); the star
is the default robot. Writes ``design_tradeoff.png`` and
``design_tradeoff.csv`` in the working folder.
"""

# %%
import matplotlib

matplotlib.use("Agg")

import numpy as np

import pentapod_kin as pk
from pentapod_kin import design
from pentapod_kin.plotting import plot_design_tradeoff

FEMUR = np.linspace(0.055, 0.105, 5)
TIBIA = np.linspace(0.10, 0.16, 5)
#: Simulated seconds per walk (the library default is 20 s).
DURATION = 10.0


# %%
robot = pk.Robot()
default = design.design_metrics(robot, duration=DURATION)
results = design.sweep(robot, axes={"femur": FEMUR, "tibia": TIBIA}, duration=DURATION,
                       progress=True)
design.save_csv(results, "design_tradeoff.csv")
fig = plot_design_tradeoff(results, default)
fig.savefig("design_tradeoff.png", dpi=110)
front = design.pareto_front(results["max_speed"], results["peak_torque"])
print(f"wrote design_tradeoff.png and design_tradeoff.csv ({results.size} designs, "
      f"{front.sum()} on the Pareto front)")
print(f"default robot: {default['max_speed']:.3f} m/s, peak torques theta/phi/alpha "
      f"{default['torque_theta']:.3f} / {default['torque_phi']:.3f} / "
      f"{default['torque_alpha']:.3f} N m")

# sphinx_gallery_thumbnail_path = "images/design_tradeoff.png"
# %%
# The figure this writes (the site does not run this example: the sweep walks
# every design for minutes):
#
# .. image:: /images/design_tradeoff.png
#    :alt: maximum sustained speed against peak joint torque
