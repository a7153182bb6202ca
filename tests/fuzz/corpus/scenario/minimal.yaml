description: "fuzz seed: every top-level key once"
program: programs/scan-top.prg
vars: {passes: 3, pass_step_mm: 20}
speeds: {full: 100, slow: 25}
links: [clean, delay50]
duration_s: 8
expect: {danger: false, program_completed: true}
