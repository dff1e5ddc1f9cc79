# Tests of the simulated camera (camera model, scenes, hdrsimsrc).
