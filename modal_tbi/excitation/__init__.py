"""Track excitation (the room for track irregularities and rail profiles).

Layer 2, above `bridges` and `trains`, below `solvers`: profiles r(x) along the track that the
interaction solvers apply at every wheel.  Nothing lives here yet; the module exists so that
the layering contract already has its place.
"""
