# exogen choose --config examples/choice.yaml: which model to use on a task nobody recorded,
# chosen without that task? This file spells out the default search (`exogen choose` with
# no --config runs the same): a study config (the base every candidate starts from) plus
# its 'choice:' block (docs/forecasting.md, "The best model for a task never seen";
# docs/protocol.md section 13.8). Each candidate runs as a study of every subset of 4 and 5
# of the 6 tasks, one model per training set (folds: whole), all sharing one unit store;
# per held-out task and horizon the candidate with the best median inner
# leave-one-training-task-out skill against constant velocity is chosen, then scored once
# on the held-out task.
dataset: {name: pearl-myopro-2023}
selection: {kind: all}
history: 2
horizons: [5, 20]
references: [zero_delta, same_step]
max_train_samples: {}
max_test_samples: null
out: runs/choice
choice:
  reference: same_step
  baseline: ridge
  rule: median          # | trimmed_mean | mean
  folds: whole          # | contiguous | shuffled (five fold models per training set)
  candidates:
    - {name: ridge, algorithm: ridge, params: {alpha: 1.0}}
    - name: ridge-no-integrated
      algorithm: ridge
      params: {alpha: 1.0}
      study: {inputs: no_integrated_angles}
    - name: boosted-ridge-residual-100
      algorithm: xgboost
      params: {max_depth: 3, learning_rate: 0.05, subsample: 0.8, reg_lambda: 10.0, n_estimators: 100}
      study: {inputs: no_integrated_angles, residual_of: ridge}
    - name: boosted-ridge-residual-200
      algorithm: xgboost
      params: {max_depth: 3, learning_rate: 0.05, subsample: 0.8, reg_lambda: 10.0, n_estimators: 200}
      study: {inputs: no_integrated_angles, residual_of: ridge}
