"""semmap"""
