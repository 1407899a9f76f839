# povscan's extractor benchmark (docs/benchmark.md): `povscan benchmark examples/benchmark.yaml -o
# out/benchmark [--extractor plugin:PATH.so]`. Three datasets, every built-in extractor (and any
# plug-in given) on each, one leaderboard with each dataset's SHA-256:
# - planar: the validation sweep of a flat target (noise, stripe width, slope, albedo, skew);
# - freeform: the first 400 frames of a spiral over a sphere on a plate (the sphere, its foot and
#   the plate round it): every slope and orientation along the line;
# - noisy_edges: the step block through the industrial CMOS sensor model, with its depth edges,
#   occlusions and laser shadows.
benchmark:
  planar: { name: planar, config: validate_planar.yaml }
  scans:
    - { name: freeform, config: sphere_on_plate.yaml, max_frames: 400 }
    - { name: noisy_edges, config: step_block_noisy.yaml }
