"""What a user runs: the terminal-entry command and its jobs."""
