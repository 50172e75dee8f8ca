// Memory bandwidth for the roofline (docs/performance.md, issue 11): the triad a = b + 3c over
// 3 x 40 M doubles (960 MB), best of 10, OpenMP threads. `just triad` builds and runs it on
// 1 and 2 threads.
#include <stdio.h>
#include <stdlib.h>
#include <omp.h>
#define N 40000000L
int main(void){
  double *a=malloc(N*8),*b=malloc(N*8),*c=malloc(N*8);
  #pragma omp parallel for
  for(long i=0;i<N;i++){a[i]=0;b[i]=1;c[i]=2;}
  double best=1e9;
  for(int r=0;r<10;r++){
    double t=omp_get_wtime();
    #pragma omp parallel for
    for(long i=0;i<N;i++) a[i]=b[i]+3.0*c[i];
    t=omp_get_wtime()-t; if(t<best)best=t;
  }
  // 3 arrays counted (2 reads + 1 write), as STREAM does; with write-allocate the traffic is 4 arrays.
  printf("threads %d: triad %.1f GB/s (STREAM count), %.1f GB/s with write-allocate\n",
    omp_get_max_threads(), 3*N*8/best/1e9, 4*N*8/best/1e9);
  return a[7] == 7.0 ? 0 : 1; // reads the result, so the loop is kept
}
