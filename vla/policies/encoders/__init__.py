"""Vision and language encoders shared by all policies."""
