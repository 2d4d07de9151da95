"""Where units run: in this process, in parallel workers, or on a dask cluster. Nothing
here decides a number, so no unit key hashes this package."""
