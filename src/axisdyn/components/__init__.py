"""Layer 2: transmission components as frozen dataclasses, validated on construction.

Every rotary stage follows :class:`axisdyn.components.stage.Stage`: a kinematic ratio, the effort
it needs at its input per unit effort at its output for each direction of power flow, and the
inertias that turn with its input and output.
"""
