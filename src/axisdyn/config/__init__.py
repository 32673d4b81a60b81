"""TOML configuration: strict validation (types, units, ranges, unknown keys) → layer-2 objects."""
