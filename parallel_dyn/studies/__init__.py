"""Generic experiment machinery: one closed-loop run by names (`simulate`) and the resumable Dask
study runner (`runner`). The book's studies live in `parallel_dyn.cases`."""
