"""A frame as a list of passes: the pass type and the culling of unread passes (graph), the
buffers passes exchange (resources), what lives one frame (context), the meshes on the
device (geometry), what a frame returns (results) and the executor that runs a plan
(executor)."""
