# A list instead of a mapping.
- domain: home
- objects: {}
