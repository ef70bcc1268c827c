"""What sits above the renderer: the command line (cli), sequences on Ray (batch), the
thesis's figures (figures), and the output helpers they share (output)."""
