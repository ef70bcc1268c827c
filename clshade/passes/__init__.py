"""The passes of a frame that are not a technique of their own: vertex processing, the
view's rasteriser stages, per-vertex and per-face lighting, the G-buffer, per-pixel shading
and the resolve.  Shadows and motion blur add theirs from clshade.shadows and clshade.motion;
clshade.pipeline puts a frame's list together."""
