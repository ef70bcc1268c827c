"""Motion blur, the thesis's third technique: what a frame does about motion (plan), the
velocity, tile and reconstruction passes (passes) and the sub-frame reference (reference).
The scene's own motion (keyframes, velocities, the exposure) is clshade.scene.animation."""
