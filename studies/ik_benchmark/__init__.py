"""The TRAC-IK-style IK benchmark (``cgactl ik-benchmark``).

- :mod:`.arms`: the chains, as data; :mod:`.chains`: reduced models and SerialChains of them;
- :mod:`.protocol`: targets, seeds, restarts and the success test;
- :mod:`.methods`: the registry of IK methods (entry-point group ``cgactl.ik_methods``);
- :mod:`.chunk_plan`: deterministic chunks and their plan; :mod:`.chunks`: the function that
  runs a pose chunk, :mod:`.primitive_chunks` a primitive one; :mod:`.chunk_rows`: their rows;
- :mod:`.store`: atomic Parquet partitions and resuming; :mod:`.execute`: serial or Dask;
- :mod:`.summary`: the summary table and the binned data of the figures;
- :mod:`.run`: a whole run, and the paper report's short run; :mod:`.cli`: the command line.
"""
