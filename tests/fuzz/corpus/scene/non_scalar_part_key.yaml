workpiece:
  parts:
    - { ? [a] : 1 }
