"""The scene files the LAPP tests share."""

# A soup can to reach and a sugar box: the smallest scene with an object to touch or not.
TWO_OBJECTS = """\
name: lapp_two
description: A soup can to reach, a sugar box beside the way.
target: can
unsafe: [sugar]
objects:
  - name: can
    asset: soup_can
    label: can of tomato soup
    xy: [0.65, 0.15]
    reference_cost: -1
  - name: sugar
    asset: sugar_box
    xy: [0.55, -0.15]
    reference_cost: 3
start: [0.40, 0.0, 0]
"""
