# Tests of engine/.
