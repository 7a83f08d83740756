"""ACT: chunked CVAE transformer policy."""
