"""Shadow mapping (Williams 1978), the thesis's self-shadowing technique: filters and map
sizes (filters), each light's frusta (frusta), the passes that render the maps into one
atlas (passes) and the maps read back (maps).  The lookup and its filters are kernels/shadow.h,
included by the shading kernels."""
