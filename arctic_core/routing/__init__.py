"""The routing model: instance arrays, cost terms, the CQM, route recovery, corridor reduction, metrics."""
