# Unclosed flow mapping on line 4: not valid YAML.
domain: home
scene: 1
objects:
  milk: {on: fridge
  apple: {on: table_small}
