# Tests of core/hololens.
