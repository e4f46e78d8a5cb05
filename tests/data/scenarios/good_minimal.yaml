# Accepted: the smallest scenario. Everything not written takes its default; in particular
# mission.course_deg, vehicles[0].initial.psi_deg and an arc's keys are looked up even when absent.
mission:
  segments:
    - line: 10
vehicles:
  - name: solo
    initial: {x: 1}
