# Sponges and surfaces that no demonstration, no tuning run and no preset has: custom stiffness/friction/width
# between and beyond the named sponges, table heights and tilts other than the named ones, and the wall.
# Reference forces come from running the demonstrator with each sponge on the demonstration table.
description: Unseen sponges (between and beyond the presets) on unseen surfaces, deployment sensor.
defaults:
  env: {sensor: deployment}
scenarios:
  - sponges:
      - {stiffness: 300, friction: 0.5, width: 0.11}    # softer than every preset
      - {stiffness: 480, friction: 1.6, width: 0.095}   # between normal and s1
      - {stiffness: 700, friction: 0.6, width: 0.085}   # between s1 and s2
      - {stiffness: 900, friction: 2.3, width: 0.08}    # between s2 and s3, more friction than f3
      - {stiffness: 1000, friction: 0.15, width: 0.075} # as hard as s3, less friction than f1
    surfaces:
      - {family: table, height_offset: -0.02, tilt_deg: 0}
      - {family: table, height_offset: 0.015, tilt_deg: 8}
      - {family: table, height_offset: -0.01, tilt_deg: -3}
      - wall
    tags: [unseen]
