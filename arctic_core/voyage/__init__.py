"""The ship on the route: POLARIS ice-class limits, vessel speed/fuel models, voyage timing."""
