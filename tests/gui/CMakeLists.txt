# Tests of gui/.
