# exogen choose --config examples/choice.yaml: which model to use on a task nobody recorded,
# chosen without that task? A study config (the base every candidate starts from) plus its
# 'choice:' block (docs/forecasting.md, "A choice made without the test task"). Each
# candidate runs as a study of every subset of 4 and 5 of the 6 tasks, all sharing one
# unit store; per held-out task the candidate with the best inner leave-one-training-task-
# out skill against constant velocity is chosen and then scored once on the held-out task.
dataset: {name: pearl-myopro-2023}
participants: [1]
selection: {kind: all}
history: 2
horizons: [5, 20]
max_test_samples: 2000
out: runs/choice
choice:
  reference: same_step
  baseline: ridge
  candidates:
    - {name: ridge, algorithm: ridge}
    - {name: ridge-history1, algorithm: ridge, study: {history: 1}}
    - {name: ridge-no-integrated, algorithm: ridge, study: {inputs: no_integrated_angles}}
    - name: ridge-no-integrated-history1
      algorithm: ridge
      study: {inputs: no_integrated_angles, history: 1}
