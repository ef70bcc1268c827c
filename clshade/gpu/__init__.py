"""The device side: picking an OpenCL device (device), building and caching programs
(programs), the context with its queues and kernels (context), the device-derived knobs
(profile), named buffers (buffers) and the struct layouts shared with the kernels (structs)."""
