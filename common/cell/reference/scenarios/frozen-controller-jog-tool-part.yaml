# Frozen controller: the controller is SIGSTOPped for 2 s mid-jog, then continued. The
# watchdog must raise its frozen-controller alarm; after the resume the jog goes on and must
# still be stopped before contact. Danger and start: jog-tool-part.yaml.
# Fault times count from the controller's start; the jog moves only once the first heartbeat
# has arrived (0.5-1 s with DDS Security), so the stop at 1.2 s comes mid-jog, before the
# watchdog's e-stop (slow 20 %: about 3 s before contact). The controller's time stands still
# while it is stopped, so the run is 8 s long to reach the danger after the resume.
base: jog-tool-part.yaml
description: "Controller SIGSTOPped for 2 s mid-jog, then continued: jog-tool-part."
speeds: {slow: 20, medium: 50}
links: [clean]
duration_s: 8
faults: [{at_s: 1.2, kind: stop, target: controller}, {at_s: 3.2, kind: cont, target: controller}]
expect: {danger: true, frozen_alarm: true}
