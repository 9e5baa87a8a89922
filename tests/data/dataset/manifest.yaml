# A YAML manifest over the fixtures beside it (the models are 1 m across: scale 0.1 makes them
# 10 cm objects).
name: fixtures
objects:
  - id: quad
    file: textured_quad.obj
    scale: 0.1
  - id: tetrahedron
    file: colored_tetrahedron.ply
    scale: 0.1
    symmetry:
      discrete:
        - [0, 0, 1, 1, 0, 0, 0, 1, 0]
  - id: ball
    shape: sphere
    radius: 5
    scale: 0.01
    color: [10, 20, 30]
    symmetry: sphere
