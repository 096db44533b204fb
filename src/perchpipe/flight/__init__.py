"""Flight mechanics: equations of motion, trim, stability and time simulation (Chapter 2, Chapter 3 dynamics)."""
