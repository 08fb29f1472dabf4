"""Rating a fleet of logs: every log through the replay, one table row each, on Dask.

logs finds the logs under the paths given; rating is the one adapter to the per-log replay
(what ``seat-occupant replay --json`` prints) and flattens it into a row; table holds the
row schema and the Parquet/CSV files; cluster runs the ratings on Dask distributed.
"""
