"""The ARES-C airframe: geometry, masses and inertia, its file and schema, and its aerodynamic loads."""
