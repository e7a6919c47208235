// placeholder until the models issue lands its sources
