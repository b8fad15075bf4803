# Tests of scenes/.
