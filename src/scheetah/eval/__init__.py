"""Measuring instruments: experiments run on policies, results as JSON first, pictures second."""
