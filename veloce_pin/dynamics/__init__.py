"""Dynamic models: the friction law of eq. (10), the numpy models (7), (9), (11), their CasADi twins, regressors, C export."""
