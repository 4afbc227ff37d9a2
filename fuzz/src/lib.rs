//! What the fuzz targets share: an allocator that makes an unbounded allocation a finding.
//!
//! Without a sanitizer libFuzzer cannot see `malloc` sizes, and a huge `Vec::with_capacity`
//! whose pages are never touched does not raise the RSS it watches. So every allocation goes
//! through [`Limited`], which aborts (a crash libFuzzer records with its input) on a single
//! request above [`MAX_ALLOCATION`] or more than [`MAX_LIVE`] bytes live at once.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Far above what any input of the corpus' sizes (at most a few hundred KB) needs.
pub const MAX_ALLOCATION: usize = 256 << 20;
/// libFuzzer's `-rss_limit_mb=2048`, counted in requested bytes.
pub const MAX_LIVE: usize = 2048 << 20;

static LIVE: AtomicUsize = AtomicUsize::new(0);

pub struct Limited;

fn refuse(size: usize) -> ! {
    // No allocation here: the message is written by hand to stderr.
    let mut digits = [0u8; 20];
    let mut n = size;
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    use std::io::Write;
    let mut e = std::io::stderr().lock();
    let _ = e.write_all(b"==hemo-fuzz== unbounded allocation of ");
    let _ = e.write_all(&digits[i..]);
    let _ = e.write_all(b" bytes\n");
    std::process::abort()
}

unsafe impl GlobalAlloc for Limited {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if layout.size() > MAX_ALLOCATION || live > MAX_LIVE {
            refuse(layout.size());
        }
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        if layout.size() > MAX_ALLOCATION || live > MAX_LIVE {
            refuse(layout.size());
        }
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            let grow = new_size - layout.size();
            let live = LIVE.fetch_add(grow, Ordering::Relaxed) + grow;
            if new_size > MAX_ALLOCATION || live > MAX_LIVE {
                refuse(new_size);
            }
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Limited = Limited;
