# Example applications.
