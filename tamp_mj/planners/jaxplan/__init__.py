"""Planners built on pyRDDLGym-jax (JaxPlan): the paper's vanilla setup and skeleton-guided JaxPlan."""
