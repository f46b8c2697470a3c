"""drake_contact: modulated dynamical systems for stable non-contact/contact transitions."""

__version__ = "0.1.0"
