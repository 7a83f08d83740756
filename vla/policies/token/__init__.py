"""Action-token policy: discretized classification head over the ACT transformer."""
