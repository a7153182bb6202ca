heartbeat:
  late_ms: 100
  lost_ms: 50
