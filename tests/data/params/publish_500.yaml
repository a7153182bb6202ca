link:
  publish_every_cycles: 500
