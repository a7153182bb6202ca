# Frozen controller: the controller is SIGSTOPped for 2 s mid-jog, then continued.
# The watchdog must raise its frozen-controller alarm; after the resume the jog goes on and must
# still be stopped before contact. Danger and start: jog-world-part.yaml.
base: jog-world-part.yaml
description: "Controller SIGSTOPped for 2 s mid-jog, then continued: jog-world-part."
speeds: {medium: 50, full: 100}
links: [clean]
faults: [{at_s: 0.8, kind: stop, target: controller}, {at_s: 2.8, kind: cont, target: controller}]
expect: {danger: true, frozen_alarm: true}
