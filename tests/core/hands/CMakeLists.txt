# Tests of core/hands.
