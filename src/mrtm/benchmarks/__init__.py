"""Benchmarks behind ``make bench``: each part measures its baseline in the same run."""
