# Random 2.5D moulds for trying the planners on parts nobody tuned them for (#18, docs/adaptive.md):
#   povscan make-parts examples/random_moulds.yaml -o out/parts            # the scene files only
#   povscan parts-study examples/random_moulds.yaml -o out/parts --predict  # every strategy, predicted
#   povscan parts-study examples/random_moulds.yaml -o out/parts            # scanned for real
# Each part: a plate and 3-7 features (bosses, ribs, walls at any angle, drafted pockets, domes),
# scanned over the plate less the margin in the scene below (the pocket mould's settings).
random_moulds:
  count: 24
  seed: 1001
  size_mm: [70, 130]    # plate sides, drawn apart for x and y
  plate_mm: 10          # the floor is the plate's top
  features: [3, 7]
  height_mm: [5, 25]    # feature tops (pocket depths) above the floor
  draft_deg: [0, 12]
  fillet_mm: [0, 4]     # top and foot rounds
  margin_mm: 5
  kinds: [boss, rib, wall, pocket, dome]
scene:
  probe: probes/paper_probe.yaml
  scan:
    pattern: raster
    standoff: 140
    speed: 50
    transit_speed: 150
    frame_rate: 100
    pass_overlap: 0.2
    pass_direction: y
