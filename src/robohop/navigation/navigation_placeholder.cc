// placeholder until the navigation issue lands its sources
