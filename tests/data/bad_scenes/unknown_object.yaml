# A misspelt object name: the error names it and suggests banana.
domain: home
scene: 1
description: bad
objects:
  bananna: {on: table_small}
