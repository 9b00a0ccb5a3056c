"""drake-wmr: finite-time trajectory tracking of a two-wheeled mobile robot.

The brain-emotional-learning terminal sliding mode controller (BEL-TSMC) and
its SMC and TSMC baselines as Drake LeafSystems, a URDF robot on a contact
MultibodyPlant, an ideal reduced-model plant, and the paper's study.

Submodules are imported on demand (``drake_wmr.robot``, ``drake_wmr.systems``,
...), so importing the package itself is cheap.
"""

__version__ = "0.1.0"
