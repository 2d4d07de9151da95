# Which inputs, history depth and regressor give the best cross-task skill at 250 ms and
# 1 s? A sensitivity grid of forecasting choices around a direct-prediction study, every
# variant a normal study sharing one unit store (docs/forecasting.md):
#   exogen sensitivity --config examples/forecast_grid.yaml --out runs/forecast-grid
#   python examples/forecast_grid_skill.py runs/forecast-grid
# A grid file is a study config (the base study every variant starts from) plus its
# 'sensitivity' block.
preset: forecast
prediction: [direct]
horizons: [5]
history: 0
algorithms:                    # the linear reference and the best nonlinear model of the
  ridge: {}                    # preset (both fit one model per output: per-output models)
  xgboost: {}
max_train_samples: {xgboost: 4000}
max_test_samples: 2000
sensitivity:
  grid:
    - folds: [contiguous]
      target: [forward_delta]
      selection: [all]
      inputs: [paper, no_integrated_angles]
      history: [0, 1, 2, 4, 8]
      horizon: [5, 20]
  restrictions: {}
