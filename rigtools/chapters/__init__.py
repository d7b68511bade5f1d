"""Chapter modules: runs and tables used by one chapter only.  Nothing in the package imports them."""
