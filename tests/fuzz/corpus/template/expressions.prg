.PROGRAM t()
  SPEED {{ speed_pct }}
{{#for i in 0..n}}
  MOVE #PPOINT({{ 10 * i }}, {{ -45 + abs(i - 2) * 3 }}, {{ round(sqrt(i) * 10) / 10 }}, 0, {{ max(1, min(i, 3)) }}, {{ (i % 2) * 15 }})
{{#for k in 0..2}}
  DELAY {{ 0.1 * (k + 1) }}
{{/for}}
{{/for}}
  MOVE #PPOINT({{ sin(30) * 100 }}, {{ cos(60) * 100 }}, {{ tan(45) }}, {{ floor(x) }}, {{ ceil(x) }}, {{ -(-(1.5e1)) }})
.END
