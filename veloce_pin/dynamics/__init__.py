"""Dynamic models: the friction law of eq. (10), the models (7), (9), (11) in numpy and CasADi, regressors, C."""
