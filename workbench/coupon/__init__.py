"""coupon"""
