# Tests of core/joint.
