"""The MuJoCo Playroom: procedural L-shaped rooms, toys and furniture, two avatars, headless rendering.

`Playroom` is the two-avatar simulation; `PlayroomEnv` the Gymnasium view of it from the solver's seat.
"""

import os

# Headless by default: EGL (Mesa's software rasterizer where there is no GPU). Must precede `import mujoco`.
os.environ.setdefault("MUJOCO_GL", "egl")
