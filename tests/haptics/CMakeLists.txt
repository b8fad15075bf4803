# Tests of haptics/.
