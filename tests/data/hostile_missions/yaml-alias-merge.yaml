base: &b {duration_s: 5.0}
mission:
  <<: *b
