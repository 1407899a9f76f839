design: { !ear_mm:r: [10, 20, 30] }
