# Tests of core/geometry.
