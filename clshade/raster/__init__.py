"""The rasteriser as a component: triangle setup -> binning into screen tiles -> fine raster
(Laine & Karras 2011's stages), its buffers, how it sizes them (counts read back, or room
from the frame before) and its prefix sums (scan)."""
