# The generalisation map of notebook 07 (make figures), learned from the forward 40 cm skill.
# Axes: numbers, lists, or {start, stop, step} (stop included); cm, kg; ground hard | soft | [K, D]
# (N/m, N*s/m), unknown to the learner. Each cell is one learning run, capped at max_trials.
max_trials: 10
grids:
  # targets: distance x box height on hard ground
  - x_cm: {start: 30, stop: 80, step: 5}
    z_cm: {start: 0, stop: 40, step: 5}
    ground: [hard]
  # conditions: flat-ground distances on three grounds, without and with a 2 kg payload
  - x_cm: {start: 30, stop: 80, step: 10}
    z_cm: 0
    ground: [hard, soft, [5000, 1000]]
    payload_kg: [0, 2]
