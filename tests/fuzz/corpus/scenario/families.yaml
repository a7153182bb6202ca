base: jog-tool-part.yaml
description: "fuzz seed: the keys of the scenario families"
speeds: {slow: 20}
links: [blind, {profile: bursty, burst: 6, direction: tx}]
faults: [{at_s: 1.2, kind: stop, target: controller}, {at_s: 3.2, kind: cont, target: controller}]
load: 2
expect: {danger: true, frozen_alarm: true}
